//! The loop's state and its outputs: the publishers, the actions, the lifecycle state, and the
//! core; each of the core's outputs goes out the one way it goes.

use super::actions::{FindServer, Nav2Client};
use super::{DIAGNOSTICS_QOS, LATCHED_QOS, Managed, Names, PACKAGE, dds, topic};
use crate::ros::clock::Clock;
use crate::ros::core::{NavOutcome, NodeCore, Output};
use crate::ros::lifecycle::State;
use crate::ros::msgs::{
    BondStatus, DiagnosticArray, DiagnosticStatus, FindObjectGoal, Header, LabelInfo, MarkerArray, OccupancyGridMsg, PoseStamped,
    RegionSubgoal, StringMsg, TfMessage, Time,
};
use crate::ros::params::{LogSeverity, Logging, NodeParams};
use ros2_client::action::{CancelHandle, ExecutingGoalHandle, GoalId, NewGoalHandle};
use ros2_client::rosout::RosoutRaw;
use ros2_client::{Node, Publisher, log::LogLevel};
use std::collections::VecDeque;
use std::rc::Rc;
use std::time::Instant;

/// What the action tasks report to the loop.
pub(super) enum Event {
    Nav2Accepted { number: u64, goal_id: GoalId },
    Nav2Ended { number: u64, outcome: NavOutcome },
    Nav2Feedback { goal_id: GoalId, distance_remaining: f32 },
    FindGoal { handle: NewGoalHandle<FindObjectGoal>, goal: Option<FindObjectGoal> },
    FindExecuting(ExecutingGoalHandle<FindObjectGoal>),
    FindCancel(CancelHandle),
    Warn(String),
}

/// Every topic the node publishes.
pub(super) struct Publishers {
    goal: Publisher<PoseStamped>,
    subgoal: Publisher<RegionSubgoal>,
    status: Publisher<StringMsg>,
    regions: Publisher<MarkerArray>,
    frontiers: Publisher<MarkerArray>,
    diagnostics: Publisher<DiagnosticArray>,
}

impl Publishers {
    pub(super) fn create(node: &mut Node, names: &Names) -> Result<Self, String> {
        let latched = |node: &mut Node, name: &str, package: &str, ty: &str| topic(node, name, package, ty, &LATCHED_QOS);
        let goal = latched(node, &names.goal, "geometry_msgs", "PoseStamped")?;
        let subgoal = latched(node, &names.subgoal, PACKAGE, "RegionSubgoal")?;
        let status = latched(node, &names.status, "std_msgs", "String")?;
        let regions = latched(node, &names.regions, "visualization_msgs", "MarkerArray")?;
        let frontiers = latched(node, &names.frontiers, "visualization_msgs", "MarkerArray")?;
        let diagnostics = topic(node, &names.diagnostics, "diagnostic_msgs", "DiagnosticArray", &DIAGNOSTICS_QOS)?;
        Ok(Publishers {
            goal: node.create_publisher(&goal, Some(LATCHED_QOS)).map_err(dds("goal_pose"))?,
            subgoal: node.create_publisher(&subgoal, Some(LATCHED_QOS)).map_err(dds("subgoal"))?,
            status: node.create_publisher(&status, Some(LATCHED_QOS)).map_err(dds("status"))?,
            regions: node.create_publisher(&regions, Some(LATCHED_QOS)).map_err(dds("regions"))?,
            frontiers: node.create_publisher(&frontiers, Some(LATCHED_QOS)).map_err(dds("frontiers"))?,
            diagnostics: node.create_publisher(&diagnostics, Some(DIAGNOSTICS_QOS)).map_err(dds("/diagnostics"))?,
        })
    }
}

/// The maps heard on the two map subscriptions (latched, and volatile for publishers that do
/// not latch), each taken once: a sample both deliver is known by its publisher and sequence
/// number. A publisher that does not latch is warned about once.
#[derive(Debug, Default)]
pub(super) struct MapSources {
    /// Each publisher's last sequence number taken.
    last: std::collections::BTreeMap<[u8; 16], i64>,
    warned: std::collections::BTreeSet<[u8; 16]>,
    /// Publishers taken before discovery said how they latch: asked again on the tick.
    pub(super) unknown: std::collections::BTreeSet<[u8; 16]>,
}

/// What to do with a map as it arrives.
#[derive(Debug, PartialEq)]
pub(super) enum MapArrival {
    /// Taken already, from the other subscription.
    Duplicate,
    /// Take it; `warn`: its publisher does not latch, first said now.
    Take { warn: bool },
}

impl MapSources {
    /// A map sample from `publisher`; `latches`: what its publisher offers, if discovery has
    /// said (DDS's default durability is volatile).
    pub(super) fn arrived(&mut self, publisher: [u8; 16], sequence: i64, latches: Option<bool>) -> MapArrival {
        match self.last.get(&publisher) {
            Some(&last) if last >= sequence => return MapArrival::Duplicate,
            _ => self.last.insert(publisher, sequence),
        };
        match latches {
            None => {
                self.unknown.insert(publisher);
                MapArrival::Take { warn: false }
            }
            Some(latches) => {
                self.unknown.remove(&publisher);
                MapArrival::Take { warn: !latches && self.warned.insert(publisher) }
            }
        }
    }

    /// What discovery now says of a publisher taken before it was known: true when it is to be
    /// warned about now (it does not latch, and was not said to).
    pub(super) fn learned(&mut self, publisher: [u8; 16], latches: bool) -> bool {
        self.unknown.remove(&publisher) && !latches && self.warned.insert(publisher)
    }
}

/// The names of the node as ROS tools show them.
pub(super) struct NodeNames {
    /// `srgnav`: the name alone, as diagnostic_updater prefixes its statuses.
    pub(super) diagnostics: String,
    /// `robot1.srgnav`: the namespace and name joined with dots, as rclcpp names a node's logger.
    pub(super) logger: String,
}

impl NodeNames {
    pub(super) fn new(namespace: &str, node: &str) -> Self {
        let ns: Vec<&str> = namespace.split('/').filter(|p| !p.is_empty()).collect();
        let logger = ns.into_iter().chain([node]).collect::<Vec<_>>().join(".");
        NodeNames { diagnostics: node.to_string(), logger }
    }
}

/// The loop's state.
pub(super) struct Io {
    pub(super) node: Rc<Node>,
    pub(super) publishers: Publishers,
    pub(super) nav2: Option<Nav2Client>,
    pub(super) find: FindServer,
    /// The parameters now (the core has a copy once configured).
    pub(super) params: NodeParams,
    pub(super) core: Option<Managed>,
    pub(super) state: State,
    /// The node's names as rclcpp gives them out: `diagnostics` prefixes its statuses
    /// (diagnostic_updater's `<node>: <task>`), `logger` is its rosout name (`ns.node`).
    pub(super) names: NodeNames,
    /// `--log-level` and where logs go.
    pub(super) logging: Logging,
    /// ROS time: the system's, or `/clock`'s with use_sim_time.
    pub(super) clock: Clock,
    pub(super) latched: Latched,
    /// A managed node's side of the bond with its lifecycle manager.
    pub(super) bond: Option<Bond>,
    /// Subscribers of `goal_pose` last counted: one more gets the current goal again.
    pub(super) goal_subscribers: usize,
}

/// A managed node's heartbeats on `bond`, as Nav2's lifecycle manager waits for after activating
/// a node (and, missing them for its `bond_timeout`, takes the node for dead).
pub(super) struct Bond {
    publisher: Publisher<BondStatus>,
    /// The bond's name: the node's name, as nav2_util's LifecycleNode names it.
    id: String,
    /// This side's id, new at each start.
    instance_id: String,
    /// Whether the last heartbeat said active.
    beating: bool,
}

/// The bond's timing, as Nav2's defaults (its manager's `bond_timeout` is 4 s).
const BOND_TIMEOUT: f32 = 4.0;
const BOND_PERIOD: f32 = 0.2;

impl Bond {
    pub(super) fn new(publisher: Publisher<BondStatus>, node_name: &str) -> Self {
        let since = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
        let instance_id = format!("{:08x}-{:016x}", std::process::id(), since.as_nanos() as u64);
        Bond { publisher, id: node_name.to_string(), instance_id, beating: false }
    }

    /// A heartbeat while active; once when the node stops being active, one that breaks the bond.
    fn beat(&mut self, active: bool, stamp: Time) {
        if !active && !self.beating {
            return;
        }
        self.beating = active;
        let status = BondStatus {
            header: Header { stamp, frame_id: String::new() },
            id: self.id.clone(),
            instance_id: self.instance_id.clone(),
            active,
            heartbeat_timeout: BOND_TIMEOUT,
            heartbeat_period: BOND_PERIOD,
        };
        if let Err(e) = self.publisher.publish(status) {
            eprintln!("[srgnav] warn: publishing a bond heartbeat failed: {e:?}");
        }
    }
}

/// What is published once and kept (transient local), as last heard: a managed node not active
/// when it came hands it to its core when activated. Only a managed node keeps it (a map can be
/// large).
pub(super) struct Latched {
    kept: bool,
    tf_static: VecDeque<TfMessage>,
    label_info: Option<LabelInfo>,
    map: Option<OccupancyGridMsg>,
}

/// `/tf_static` messages kept (each broadcaster latches its last one).
const TF_STATIC_KEPT: usize = 64;

impl Latched {
    pub(super) fn new(managed: bool) -> Self {
        Latched { kept: managed, tf_static: VecDeque::new(), label_info: None, map: None }
    }

    pub(super) fn tf_static(&mut self, msg: &TfMessage) {
        if !self.kept {
            return;
        }
        self.tf_static.push_back(msg.clone());
        if self.tf_static.len() > TF_STATIC_KEPT {
            self.tf_static.pop_front();
        }
    }

    pub(super) fn label_info(&mut self, msg: &LabelInfo) {
        if self.kept {
            self.label_info = Some(msg.clone());
        }
    }

    pub(super) fn map(&mut self, msg: &OccupancyGridMsg) {
        if self.kept {
            self.map = Some(msg.clone());
        }
    }
}

impl Io {
    /// Runs `f` on the core when the node is active (a managed node that is not ignores its
    /// inputs), and sends what it gives.
    pub(super) fn with_core(&mut self, f: impl FnOnce(&mut NodeCore) -> Vec<Output>) {
        if self.state != State::Active {
            return;
        }
        let Some(managed) = self.core.as_mut() else { return };
        for output in f(&mut managed.core) {
            self.send(output);
        }
    }

    pub(super) fn send(&mut self, output: Output) {
        let sent = match output {
            Output::Goal(goal) => self.publishers.goal.publish(goal).map_err(|e| format!("{e:?}")),
            Output::Subgoal(subgoal) => self.publishers.subgoal.publish(subgoal).map_err(|e| format!("{e:?}")),
            Output::Status(text) => self.publishers.status.publish(StringMsg { data: text }).map_err(|e| format!("{e:?}")),
            Output::Regions(markers) => self.publishers.regions.publish(markers).map_err(|e| format!("{e:?}")),
            Output::Frontiers(markers) => self.publishers.frontiers.publish(markers).map_err(|e| format!("{e:?}")),
            Output::NavigateTo { number, goal } => {
                if let Some(nav2) = self.nav2.as_mut() {
                    nav2.send(number, goal, self.params.behavior_tree.clone());
                }
                Ok(())
            }
            Output::CancelNavigation(number) => {
                if let Some(nav2) = self.nav2.as_mut() {
                    nav2.cancel(number);
                }
                Ok(())
            }
            Output::FindFeedback(feedback) => {
                self.find.feedback(feedback);
                Ok(())
            }
            Output::FindEnded(end) => {
                self.find.finish(end);
                Ok(())
            }
            Output::Warn(text) => {
                self.log(LogLevel::Warn, &text);
                Ok(())
            }
            Output::Info(text) => {
                self.log(LogLevel::Info, &text);
                Ok(())
            }
        };
        if let Err(e) = sent {
            eprintln!("[srgnav] warn: publishing failed: {e}");
        }
    }

    pub(super) fn log(&self, level: LogLevel, text: &str) {
        let severity = match level {
            LogLevel::Debug => LogSeverity::Debug,
            LogLevel::Info => LogSeverity::Info,
            LogLevel::Warn => LogSeverity::Warn,
            LogLevel::Error => LogSeverity::Error,
            LogLevel::Fatal => LogSeverity::Fatal,
        };
        if severity < self.logging.threshold(&self.names.logger) {
            return;
        }
        if self.logging.stdout {
            eprintln!("[{}] {}: {text}", self.names.logger, format!("{severity:?}").to_lowercase());
        }
        let stamp = ros2_client::builtin_interfaces::Time::from_nanos(self.clock.now().nanos());
        self.node.rosout_raw(stamp, level, &self.names.logger, text, file!(), "", line!());
    }

    pub(super) fn warn_read(&mut self, what: &str, e: impl std::fmt::Debug) {
        self.send(Output::Warn(format!("a {what} message could not be read: {e:?}")));
    }

    pub(super) fn on_event(&mut self, event: Event, now: Instant) {
        match event {
            Event::Nav2Accepted { number, goal_id } => {
                if let Some(nav2) = self.nav2.as_mut() {
                    nav2.accepted(number, goal_id);
                }
                self.with_core(|core| {
                    core.on_nav2_accepted(number);
                    Vec::new()
                });
            }
            Event::Nav2Ended { number, outcome } => {
                if let Some(nav2) = self.nav2.as_mut() {
                    nav2.ended(number);
                }
                self.with_core(|core| core.on_nav2_result(number, outcome, now));
            }
            Event::Nav2Feedback { goal_id, distance_remaining } => {
                if let Some(number) = self.nav2.as_ref().and_then(|n| n.number_of(&goal_id)) {
                    self.with_core(|core| {
                        core.on_nav2_feedback(number, distance_remaining);
                        Vec::new()
                    });
                }
            }
            Event::FindGoal { handle, goal } => self.on_find_goal(handle, goal, now),
            Event::FindExecuting(handle) => self.find.executing(handle),
            Event::FindCancel(cancel) => {
                if self.find.cancel(cancel) {
                    self.with_core(|core| core.on_find_object_cancel(now));
                }
            }
            Event::Warn(text) => self.send(Output::Warn(text)),
        }
    }

    /// A FindObject goal: taken when the node is active and the core can start its episode.
    fn on_find_goal(&mut self, handle: NewGoalHandle<FindObjectGoal>, goal: Option<FindObjectGoal>, now: Instant) {
        let started = match (goal, self.core.as_mut()) {
            (Some(goal), Some(managed)) if self.state == State::Active => {
                managed.core.on_find_object(&goal, now).map_err(|why| format!("refused a FindObject goal for `{}`: {why}", goal.target))
            }
            (None, _) => Err("refused a FindObject goal that could not be read".into()),
            _ => Err(format!("refused a FindObject goal: the node is {}, not active", self.state.label())),
        };
        match started {
            Ok(outputs) => {
                // the goal before it ends (in `outputs`) before this one is taken
                for output in outputs {
                    self.send(output);
                }
                self.find.accept(handle);
            }
            Err(why) => {
                self.find.reject(handle);
                self.send(Output::Warn(why));
            }
        }
    }

    /// With goals on `goal_pose`, a subscriber that joined (bt_navigator, whose subscription
    /// is volatile and so hears no latched goal) gets the current goal; every tick.
    pub(super) fn goal_pose_to_new_subscribers(&mut self) {
        if self.params.goal_interface != "goal_pose" {
            return;
        }
        let count = self.publishers.goal.get_subscription_count(&self.node);
        if count > self.goal_subscribers {
            self.with_core(|core| core.goal_pose_for_new_subscriber().into_iter().collect());
        }
        self.goal_subscribers = count;
    }

    /// The bond's heartbeat, every tick (of [`BOND_PERIOD`]).
    pub(super) fn heartbeat(&mut self) {
        let active = self.state == State::Active;
        let stamp = self.clock.now();
        if let Some(bond) = self.bond.as_mut() {
            bond.beat(active, stamp);
        }
    }

    /// Hands the core what was published once, as if it came now (the node is being activated:
    /// not active yet, so not through [`Io::with_core`]).
    pub(super) fn replay_latched(&mut self, now: Instant) {
        let Some(managed) = self.core.as_mut() else { return };
        let core = &mut managed.core;
        let mut out: Vec<Output> = self.latched.tf_static.iter().flat_map(|msg| core.on_tf(msg, true, now)).collect();
        out.extend(self.latched.label_info.iter().flat_map(|msg| core.on_label_info(msg)));
        out.extend(self.latched.map.clone().into_iter().flat_map(|msg| core.on_map(msg, now)));
        for output in out {
            self.send(output);
        }
    }

    pub(super) fn publish_diagnostics(&mut self, now: Instant) {
        let name = self.names.diagnostics.clone();
        let array = match (&self.core, self.state) {
            (Some(managed), State::Active) => managed.core.diagnostics(&name, &managed.model, now),
            _ => DiagnosticArray {
                header: Header { stamp: self.clock.now(), frame_id: String::new() },
                status: vec![DiagnosticStatus {
                    level: DiagnosticStatus::STALE,
                    name: format!("{name}: inputs"),
                    message: format!("lifecycle state {}: not processing", self.state.label()),
                    hardware_id: name.clone(),
                    values: Vec::new(),
                }],
            },
        };
        if let Err(e) = self.publishers.diagnostics.publish(array) {
            eprintln!("[srgnav] warn: publishing diagnostics failed: {e:?}");
        }
    }

    /// Before exit: a goal of ours with Nav2 is cancelled, so the robot does not drive on.
    pub(super) fn shut_down(&mut self) {
        if let (Some(managed), Some(nav2)) = (self.core.as_ref(), self.nav2.as_mut())
            && let Some(number) = managed.core.navigation()
        {
            nav2.cancel_at_exit(number);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_map_both_subscriptions_deliver_is_taken_once_and_a_publisher_that_does_not_latch_is_warned_about_once() {
        let mut sources = MapSources::default();
        let (latching, volatile) = ([1; 16], [2; 16]);
        assert_eq!(sources.arrived(latching, 1, Some(true)), MapArrival::Take { warn: false });
        assert_eq!(sources.arrived(latching, 1, Some(true)), MapArrival::Duplicate, "the same sample on the other subscription");
        assert_eq!(sources.arrived(latching, 2, Some(true)), MapArrival::Take { warn: false });
        assert_eq!(sources.arrived(volatile, 1, None), MapArrival::Take { warn: false }, "not discovered yet: nothing said");
        assert_eq!(sources.arrived(volatile, 2, Some(false)), MapArrival::Take { warn: true });
        assert_eq!(sources.arrived(volatile, 3, Some(false)), MapArrival::Take { warn: false }, "said once");
        // one map before discovery, and none after: said when discovery tells, once
        let late = [3; 16];
        assert_eq!(sources.arrived(late, 1, None), MapArrival::Take { warn: false });
        assert!(sources.learned(late, false));
        assert!(!sources.learned(late, false), "said once");
        assert!(!sources.learned(latching, false), "only publishers taken unknown are asked about");
    }

    #[test]
    fn loggers_are_named_as_rclcpp_names_them() {
        assert_eq!(NodeNames::new("/", "srgnav").logger, "srgnav");
        let names = NodeNames::new("/robot1/arm", "srgnav");
        assert_eq!((names.logger.as_str(), names.diagnostics.as_str()), ("robot1.arm.srgnav", "srgnav"));
    }
}
