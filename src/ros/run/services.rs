//! The node's services: the six `rcl_interfaces` parameter services (`ros2 param`), over
//! [`param_service`]'s declarations, and, on a managed node only, the five `lifecycle_msgs`
//! services of rclcpp's LifecycleNode (`ros2 lifecycle`, Nav2's lifecycle manager), over
//! [`lifecycle`]'s state machine.

use super::io::Io;
use super::{SERVICE_QOS, configure, dds};
use crate::ros::core::Output;
use crate::ros::lifecycle::{self, Edge, Outcome, State, Transition};
use crate::ros::msgs::{
    ChangeStateRequest, ChangeStateResponse, GetAvailableStatesResponse, GetAvailableTransitionsResponse, GetStateRequest,
    GetStateResponse, LifecycleState, LifecycleTransition, TransitionDescription, TransitionEvent,
};
use crate::ros::param_service::{self, ParamValue, Range, Takes};
use futures::stream::{LocalBoxStream, StreamExt};
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, DescribeParametersResponse, GetParameterTypesRequest, GetParameterTypesResponse, GetParametersRequest,
    GetParametersResponse, ListParametersRequest, ListParametersResponse, ListParametersResult, SetParametersAtomicallyResponse,
    SetParametersRequest, SetParametersResponse,
};
use ros2_client::{MessageTypeName, Name, Node, Publisher, RmwRequestId, Server, ServiceMapping, ServiceTypeName, log::LogLevel};
use std::time::Instant;

/// A request to one of the services.
pub(super) enum Request {
    Get(RmwRequestId, GetParametersRequest),
    Types(RmwRequestId, GetParameterTypesRequest),
    Set(RmwRequestId, SetParametersRequest),
    SetAtomically(RmwRequestId, SetParametersRequest),
    List(RmwRequestId, ListParametersRequest),
    Describe(RmwRequestId, DescribeParametersRequest),
    ChangeState(RmwRequestId, ChangeStateRequest),
    GetState(RmwRequestId),
    AvailableStates(RmwRequestId),
    AvailableTransitions(RmwRequestId),
    TransitionGraph(RmwRequestId),
    Unreadable(String),
}

pub(super) struct Servers {
    get: Server<GetParametersRequest, GetParametersResponse>,
    types: Server<GetParameterTypesRequest, GetParameterTypesResponse>,
    set: Server<SetParametersRequest, SetParametersResponse>,
    set_atomically: Server<SetParametersRequest, SetParametersAtomicallyResponse>,
    list: Server<ListParametersRequest, ListParametersResponse>,
    describe: Server<DescribeParametersRequest, DescribeParametersResponse>,
    /// Only on a managed node (`lifecycle: true`), as only rclcpp's LifecycleNode has them.
    lifecycle: Option<LifecycleServers>,
}

struct LifecycleServers {
    change_state: Server<ChangeStateRequest, ChangeStateResponse>,
    get_state: Server<GetStateRequest, GetStateResponse>,
    available_states: Server<GetStateRequest, GetAvailableStatesResponse>,
    available_transitions: Server<GetStateRequest, GetAvailableTransitionsResponse>,
    transition_graph: Server<GetStateRequest, GetAvailableTransitionsResponse>,
    transition_event: Publisher<TransitionEvent>,
}

fn server<Req, Resp>(node: &mut Node, base: &str, service: &str, package: &str, ty: &str) -> Result<Server<Req, Resp>, String>
where
    Req: ros2_client::Message + Clone + 'static,
    Resp: ros2_client::Message + 'static,
{
    let full = format!("{base}/{service}");
    let name = Name::parse(&full).map_err(dds(&full))?;
    node.create_server(ServiceMapping::Enhanced, &name, &ServiceTypeName::new(package, ty), SERVICE_QOS, SERVICE_QOS).map_err(dds(&full))
}

impl Servers {
    /// The services under the node's name `base` (`/ns/node/get_parameters`, ...); the
    /// lifecycle's too when `managed`.
    pub(super) fn create(node: &mut Node, base: &str, managed: bool) -> Result<Self, String> {
        Ok(Servers {
            get: server(node, base, "get_parameters", "rcl_interfaces", "GetParameters")?,
            types: server(node, base, "get_parameter_types", "rcl_interfaces", "GetParameterTypes")?,
            set: server(node, base, "set_parameters", "rcl_interfaces", "SetParameters")?,
            set_atomically: server(node, base, "set_parameters_atomically", "rcl_interfaces", "SetParametersAtomically")?,
            list: server(node, base, "list_parameters", "rcl_interfaces", "ListParameters")?,
            describe: server(node, base, "describe_parameters", "rcl_interfaces", "DescribeParameters")?,
            lifecycle: if managed { Some(LifecycleServers::create(node, base)?) } else { None },
        })
    }

    /// Every service's requests, as one stream.
    pub(super) fn requests(&self) -> LocalBoxStream<'_, Request> {
        fn of<'a, Req, Resp>(server: &'a Server<Req, Resp>, request: fn(RmwRequestId, Req) -> Request) -> LocalBoxStream<'a, Request>
        where
            Req: ros2_client::Message + Clone + 'static,
            Resp: ros2_client::Message + 'static,
        {
            server
                .receive_request_stream()
                .map(move |r| match r {
                    Ok((id, req)) => request(id, req),
                    Err(e) => Request::Unreadable(format!("{e:?}")),
                })
                .boxed_local()
        }
        let mut streams = vec![
            of(&self.get, Request::Get),
            of(&self.types, Request::Types),
            of(&self.set, Request::Set),
            of(&self.set_atomically, Request::SetAtomically),
            of(&self.list, Request::List),
            of(&self.describe, Request::Describe),
        ];
        if let Some(l) = &self.lifecycle {
            streams.extend([
                of(&l.change_state, Request::ChangeState),
                of(&l.get_state, |id, _| Request::GetState(id)),
                of(&l.available_states, |id, _| Request::AvailableStates(id)),
                of(&l.available_transitions, |id, _| Request::AvailableTransitions(id)),
                of(&l.transition_graph, |id, _| Request::TransitionGraph(id)),
            ]);
        }
        futures::stream::select_all(streams).boxed_local()
    }

    pub(super) fn answer(&self, io: &mut Io, request: Request, now: Instant) {
        let sent = match request {
            Request::Get(id, req) => {
                let values = req.names.iter().map(|n| raw_value(param_service::get(&io.params, n))).collect();
                self.get.send_response(id, GetParametersResponse { values })
            }
            Request::Types(id, req) => {
                let values = req.names.iter().map(|n| raw_value(param_service::get(&io.params, n)).ptype).collect();
                self.types.send_response(id, GetParameterTypesResponse { values })
            }
            Request::Set(id, req) => {
                let results = req.parameter.iter().map(|p| result(set_one(io, p))).collect();
                self.set.send_response(id, SetParametersResponse { results })
            }
            Request::SetAtomically(id, req) => {
                let outcome = set_all(io, &req.parameter);
                self.set_atomically.send_response(id, SetParametersAtomicallyResponse { result: result(outcome) })
            }
            Request::List(id, req) => {
                let names = param_service::SPECS
                    .iter()
                    .map(|s| s.name.to_string())
                    // as rclcpp: a prefix names a parameter, or a namespace of them (`prefix.`)
                    .filter(|n| req.prefixes.is_empty() || req.prefixes.iter().any(|p| n == p || n.starts_with(&format!("{p}."))))
                    .collect();
                self.list.send_response(id, ListParametersResponse { result: ListParametersResult { names, prefixes: Vec::new() } })
            }
            Request::Describe(id, req) => {
                let values = req.names.iter().map(|n| descriptor(io, n)).collect();
                self.describe.send_response(id, DescribeParametersResponse { values })
            }
            Request::ChangeState(..)
            | Request::GetState(_)
            | Request::AvailableStates(_)
            | Request::AvailableTransitions(_)
            | Request::TransitionGraph(_) => match &self.lifecycle {
                Some(l) => l.answer(io, request, now),
                None => Ok(()), // no lifecycle server exists to ask
            },
            Request::Unreadable(e) => {
                io.send(Output::Warn(format!("a service request could not be read: {e}")));
                Ok(())
            }
        };
        if let Err(e) = sent {
            io.send(Output::Warn(format!("a service response could not be sent: {e:?}")));
        }
    }
}

impl LifecycleServers {
    fn create(node: &mut Node, base: &str) -> Result<Self, String> {
        let events = format!("{base}/transition_event");
        let topic = node
            .create_topic(
                &Name::parse(&events).map_err(dds(&events))?,
                MessageTypeName::new("lifecycle_msgs", "TransitionEvent"),
                &SERVICE_QOS,
            )
            .map_err(dds(&events))?;
        Ok(LifecycleServers {
            change_state: server(node, base, "change_state", "lifecycle_msgs", "ChangeState")?,
            get_state: server(node, base, "get_state", "lifecycle_msgs", "GetState")?,
            available_states: server(node, base, "get_available_states", "lifecycle_msgs", "GetAvailableStates")?,
            available_transitions: server(node, base, "get_available_transitions", "lifecycle_msgs", "GetAvailableTransitions")?,
            transition_graph: server(node, base, "get_transition_graph", "lifecycle_msgs", "GetAvailableTransitions")?,
            transition_event: node.create_publisher(&topic, Some(SERVICE_QOS)).map_err(dds(&events))?,
        })
    }

    fn answer(&self, io: &mut Io, request: Request, now: Instant) -> Result<(), ros2_client::WriteError<()>> {
        match request {
            Request::ChangeState(id, req) => {
                let success = self.change_state(io, &req.transition, now);
                self.change_state.send_response(id, ChangeStateResponse { success })
            }
            Request::GetState(id) => self.get_state.send_response(id, GetStateResponse { current_state: state_msg(io.state) }),
            Request::AvailableStates(id) => {
                let available_states = State::ALL.into_iter().map(state_msg).collect();
                self.available_states.send_response(id, GetAvailableStatesResponse { available_states })
            }
            Request::AvailableTransitions(id) => {
                let available_transitions = lifecycle::available(io.state).into_iter().map(description).collect();
                self.available_transitions.send_response(id, GetAvailableTransitionsResponse { available_transitions })
            }
            Request::TransitionGraph(id) => {
                let available_transitions = lifecycle::graph().into_iter().map(description).collect();
                self.transition_graph.send_response(id, GetAvailableTransitionsResponse { available_transitions })
            }
            _ => Ok(()),
        }
    }

    /// Makes a lifecycle transition, with rcl_lifecycle's two events (into the transition
    /// state, then out of it by how the node's part went); false (with the reason logged)
    /// when it is refused or its callback fails.
    fn change_state(&self, io: &mut Io, asked: &LifecycleTransition, now: Instant) -> bool {
        let transition = match lifecycle::requested(io.state, asked.id, &asked.label) {
            Ok(t) => t,
            Err(why) => {
                io.send(Output::Warn(format!("lifecycle: refused: {why}")));
                return false;
            }
        };
        self.publish(io, transition.edge());
        let outcome = match enter(io, transition, now) {
            Ok(()) => Outcome::Success,
            Err(why) => {
                io.send(Output::Warn(format!("lifecycle: {} failed: {why}", transition.label())));
                Outcome::Failure
            }
        };
        let ending = transition.ending(outcome);
        self.publish(io, ending);
        let (from, to) = (transition.start(), ending.goal);
        io.state = to;
        io.log(LogLevel::Info, &format!("lifecycle: {} -> {}", from.label(), to.label()));
        io.send(Output::Status(if to == State::Active { "idle".into() } else { format!("lifecycle: {}", to.label()) }));
        outcome == Outcome::Success
    }

    fn publish(&self, io: &Io, edge: Edge) {
        let TransitionDescription { transition, start_state, goal_state } = description(edge);
        let event = TransitionEvent { timestamp: io.clock.now().nanos().max(0) as u64, transition, start_state, goal_state };
        if let Err(e) = self.transition_event.publish(event) {
            eprintln!("[srgnav] warn: publishing a transition event failed: {e:?}");
        }
    }
}

fn state_msg(state: State) -> LifecycleState {
    LifecycleState { id: state.id(), label: state.label().into() }
}

fn description(edge: Edge) -> TransitionDescription {
    TransitionDescription {
        transition: LifecycleTransition { id: edge.id, label: edge.label.into() },
        start_state: state_msg(edge.start),
        goal_state: state_msg(edge.goal),
    }
}

/// What a transition does to the node: configure loads the model, cleanup and shutdown drop
/// it; deactivate (and any shutdown) ends the episode under way and its Nav2 goal.
fn enter(io: &mut Io, transition: Transition, now: Instant) -> Result<(), String> {
    if matches!(transition, Transition::Deactivate | Transition::ActiveShutdown) {
        io.with_core(|core| core.on_deactivate(now));
    }
    match transition {
        Transition::Configure => {
            io.core = Some(configure(&io.params, &io.clock).map_err(|(_, why)| why)?);
            // the new core numbers its Nav2 goals afresh
            if let Some(nav2) = io.nav2.as_mut() {
                nav2.forget_all();
            }
        }
        Transition::Cleanup | Transition::UnconfiguredShutdown | Transition::InactiveShutdown | Transition::ActiveShutdown => {
            io.core = None
        }
        // what came only once while inactive (static transforms, LabelInfo, a latched map)
        Transition::Activate => io.replay_latched(now),
        Transition::Deactivate => {}
    }
    Ok(())
}

fn set_one(io: &mut Io, p: &raw::Parameter) -> Result<(), String> {
    set_all(io, std::slice::from_ref(p))
}

/// Sets every parameter or none; the core takes the new values at once.
fn set_all(io: &mut Io, parameters: &[raw::Parameter]) -> Result<(), String> {
    let mut params = io.params.clone();
    for p in parameters {
        let value = from_raw(&p.value).ok_or_else(|| format!("`{}`: the value's type is not one a parameter of this node has", p.name))?;
        params = param_service::set(&params, &p.name, value)?;
    }
    if let Some(managed) = io.core.as_mut() {
        managed.core.set_params(params.clone());
    }
    let names: Vec<&str> = parameters.iter().map(|p| p.name.as_str()).collect();
    io.log(LogLevel::Info, &format!("parameters set: {}", names.join(", ")));
    // ros2-client's store mirrors ours so that it announces each change on /parameter_events,
    // as rclcpp does
    for name in names {
        if let Some(value) = param_service::get(&params, name)
            && let Err(e) = io.node.set_parameter(name, client_value(value))
        {
            io.send(Output::Warn(format!("/parameter_events: `{name}` could not be announced: {e}")));
        }
    }
    io.params = params;
    Ok(())
}

fn result(outcome: Result<(), String>) -> raw::SetParametersResult {
    match outcome {
        Ok(()) => raw::SetParametersResult { successful: true, reason: String::new() },
        Err(reason) => raw::SetParametersResult { successful: false, reason },
    }
}

fn from_raw(value: &raw::ParameterValue) -> Option<ParamValue> {
    match value.ptype {
        raw::ParameterType::BOOL => Some(ParamValue::Bool(value.boolean_value)),
        raw::ParameterType::INTEGER => Some(ParamValue::Integer(value.int_value)),
        raw::ParameterType::DOUBLE => Some(ParamValue::Double(value.double_value)),
        raw::ParameterType::STRING => Some(ParamValue::Text(value.string_value.clone())),
        _ => None,
    }
}

fn raw_value(value: Option<ParamValue>) -> raw::ParameterValue {
    value.map_or(ros2_client::ParameterValue::NotSet, client_value).into()
}

/// A value as ros2-client's own parameter store holds it.
pub(super) fn client_value(value: ParamValue) -> ros2_client::ParameterValue {
    match value {
        ParamValue::Bool(b) => ros2_client::ParameterValue::Boolean(b),
        ParamValue::Integer(i) => ros2_client::ParameterValue::Integer(i),
        ParamValue::Double(d) => ros2_client::ParameterValue::Double(d),
        ParamValue::Text(s) => ros2_client::ParameterValue::String(s),
    }
}

fn descriptor(io: &Io, name: &str) -> raw::ParameterDescriptor {
    let spec = param_service::find(name);
    let (integer_range, floating_point_range) = match spec.map(|s| s.range) {
        Some(Range::Integer(from_value, to_value)) => (vec![raw::IntegerRange { from_value, to_value, step: 0 }], vec![]),
        Some(Range::Double(from_value, to_value)) => (vec![], vec![raw::FloatingPointRange { from_value, to_value, step: 0.0 }]),
        _ => (vec![], vec![]),
    };
    let constraints = match spec.map(|s| s.takes) {
        Some(Takes::Now) => "takes effect at once",
        Some(Takes::NextEpisode) => "takes effect from the next episode",
        Some(Takes::Start) => "read-only: set at start",
        None => "",
    };
    raw::ParameterDescriptor {
        name: name.into(),
        r#type: raw_value(param_service::get(&io.params, name)).ptype,
        description: spec.map_or("no such parameter", |s| s.description).into(),
        additional_constraints: constraints.into(),
        read_only: spec.is_none_or(|s| s.takes == Takes::Start),
        dynamic_typing: false,
        floating_point_range,
        integer_range,
    }
}
