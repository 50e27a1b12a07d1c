//! The node's services: the six `rcl_interfaces` parameter services (`ros2 param`), over
//! [`param_service`]'s declarations, and the `lifecycle_msgs` services Nav2's lifecycle manager
//! calls (`change_state`, `get_state`), over [`lifecycle`]'s state machine.

use super::io::Io;
use super::{SERVICE_QOS, configure, dds};
use crate::ros::core::Output;
use crate::ros::lifecycle::{self, State, Transition};
use crate::ros::msgs::{
    ChangeStateRequest, ChangeStateResponse, GetStateRequest, GetStateResponse, LifecycleState, LifecycleTransition, TransitionEvent,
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
    Unreadable(String),
}

pub(super) struct Servers {
    get: Server<GetParametersRequest, GetParametersResponse>,
    types: Server<GetParameterTypesRequest, GetParameterTypesResponse>,
    set: Server<SetParametersRequest, SetParametersResponse>,
    set_atomically: Server<SetParametersRequest, SetParametersAtomicallyResponse>,
    list: Server<ListParametersRequest, ListParametersResponse>,
    describe: Server<DescribeParametersRequest, DescribeParametersResponse>,
    change_state: Server<ChangeStateRequest, ChangeStateResponse>,
    get_state: Server<GetStateRequest, GetStateResponse>,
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
    /// The services under the node's name `base` (`/ns/node/get_parameters`, ...).
    pub(super) fn create(node: &mut Node, base: &str) -> Result<Self, String> {
        let events = format!("{base}/transition_event");
        let topic = node
            .create_topic(
                &Name::parse(&events).map_err(dds(&events))?,
                MessageTypeName::new("lifecycle_msgs", "TransitionEvent"),
                &SERVICE_QOS,
            )
            .map_err(dds(&events))?;
        Ok(Servers {
            get: server(node, base, "get_parameters", "rcl_interfaces", "GetParameters")?,
            types: server(node, base, "get_parameter_types", "rcl_interfaces", "GetParameterTypes")?,
            set: server(node, base, "set_parameters", "rcl_interfaces", "SetParameters")?,
            set_atomically: server(node, base, "set_parameters_atomically", "rcl_interfaces", "SetParametersAtomically")?,
            list: server(node, base, "list_parameters", "rcl_interfaces", "ListParameters")?,
            describe: server(node, base, "describe_parameters", "rcl_interfaces", "DescribeParameters")?,
            change_state: server(node, base, "change_state", "lifecycle_msgs", "ChangeState")?,
            get_state: server(node, base, "get_state", "lifecycle_msgs", "GetState")?,
            transition_event: node.create_publisher(&topic, Some(SERVICE_QOS)).map_err(dds(&events))?,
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
        futures::stream::select_all([
            of(&self.get, Request::Get),
            of(&self.types, Request::Types),
            of(&self.set, Request::Set),
            of(&self.set_atomically, Request::SetAtomically),
            of(&self.list, Request::List),
            of(&self.describe, Request::Describe),
            of(&self.change_state, Request::ChangeState),
            of(&self.get_state, |id, _| Request::GetState(id)),
        ])
        .boxed_local()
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
            Request::ChangeState(id, req) => {
                let success = self.change_state(io, &req.transition, now);
                self.change_state.send_response(id, ChangeStateResponse { success })
            }
            Request::GetState(id) => {
                let current_state = LifecycleState { id: io.state.id(), label: io.state.label().into() };
                self.get_state.send_response(id, GetStateResponse { current_state })
            }
            Request::Unreadable(e) => {
                io.send(Output::Warn(format!("a service request could not be read: {e}")));
                Ok(())
            }
        };
        if let Err(e) = sent {
            io.send(Output::Warn(format!("a service response could not be sent: {e:?}")));
        }
    }

    /// Makes a lifecycle transition; false (with the reason logged) when it cannot be made.
    fn change_state(&self, io: &mut Io, asked: &LifecycleTransition, now: Instant) -> bool {
        let transition = match lifecycle::requested(io.state, asked.id, &asked.label) {
            Ok(t) => t,
            Err(why) => {
                io.send(Output::Warn(format!("lifecycle: refused: {why}")));
                return false;
            }
        };
        let (from, to) = transition.between();
        if let Err(why) = enter(io, transition, now) {
            io.send(Output::Warn(format!("lifecycle: {} failed: {why}; staying {}", transition.label(), from.label())));
            return false;
        }
        io.state = to;
        io.log(LogLevel::Info, &format!("lifecycle: {} -> {}", from.label(), to.label()));
        io.send(Output::Status(if to == State::Active { "idle".into() } else { format!("lifecycle: {}", to.label()) }));
        let state = |s: State| LifecycleState { id: s.id(), label: s.label().into() };
        let event = TransitionEvent {
            timestamp: std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64),
            transition: LifecycleTransition { id: transition.id(), label: transition.label().into() },
            start_state: state(from),
            goal_state: state(to),
        };
        if let Err(e) = self.transition_event.publish(event) {
            eprintln!("[srgnav] warn: publishing a transition event failed: {e:?}");
        }
        true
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
            io.core = Some(configure(&io.params).map_err(|(_, why)| why)?);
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
    let value = match value {
        None => ros2_client::ParameterValue::NotSet,
        Some(ParamValue::Bool(b)) => ros2_client::ParameterValue::Boolean(b),
        Some(ParamValue::Integer(i)) => ros2_client::ParameterValue::Integer(i),
        Some(ParamValue::Double(d)) => ros2_client::ParameterValue::Double(d),
        Some(ParamValue::Text(s)) => ros2_client::ParameterValue::String(s),
    };
    value.into()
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
