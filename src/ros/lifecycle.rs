//! The managed-node state machine of ROS 2 (`lifecycle_msgs`), as rcl_lifecycle's default
//! graph defines it and Nav2's lifecycle manager drives it: unconfigured -> (configure)
//! configuring -> inactive -> (activate) activating -> active, back with deactivate and
//! cleanup, shutdown from any primary state to finalized. Each primary transition passes
//! through its transition state and leaves it by the outcome of the node's callback, as
//! rcl_lifecycle does, so a transition is two events. ros2-client has none of this; the
//! services that carry it are in `run`.

/// A state, with `lifecycle_msgs/State`'s id: the primary states and the transition states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Unknown = 0,
    Unconfigured = 1,
    Inactive = 2,
    Active = 3,
    Finalized = 4,
    Configuring = 10,
    CleaningUp = 11,
    ShuttingDown = 12,
    Activating = 13,
    Deactivating = 14,
    ErrorProcessing = 15,
}

impl State {
    /// Every state, in the order rcl_lifecycle registers them (`get_available_states`).
    pub const ALL: [State; 11] = [
        State::Unknown,
        State::Unconfigured,
        State::Inactive,
        State::Active,
        State::Finalized,
        State::Configuring,
        State::CleaningUp,
        State::ShuttingDown,
        State::Activating,
        State::Deactivating,
        State::ErrorProcessing,
    ];

    pub fn label(self) -> &'static str {
        match self {
            State::Unknown => "unknown",
            State::Unconfigured => "unconfigured",
            State::Inactive => "inactive",
            State::Active => "active",
            State::Finalized => "finalized",
            State::Configuring => "configuring",
            State::CleaningUp => "cleaningup",
            State::ShuttingDown => "shuttingdown",
            State::Activating => "activating",
            State::Deactivating => "deactivating",
            State::ErrorProcessing => "errorprocessing",
        }
    }

    pub fn id(self) -> u8 {
        self as u8
    }
}

/// A transition the node is asked for, with `lifecycle_msgs/Transition`'s id: one that leaves
/// a primary state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Transition {
    Configure = 1,
    Cleanup = 2,
    Activate = 3,
    Deactivate = 4,
    UnconfiguredShutdown = 5,
    InactiveShutdown = 6,
    ActiveShutdown = 7,
}

/// How the node's callback for a transition ended, as rclcpp's `CallbackReturn`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Success,
    Failure,
    Error,
}

/// One edge of the graph, as `lifecycle_msgs/TransitionDescription` carries it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Edge {
    pub id: u8,
    pub label: &'static str,
    pub start: State,
    pub goal: State,
}

impl Transition {
    const ALL: [Transition; 7] = [
        Transition::Configure,
        Transition::Cleanup,
        Transition::Activate,
        Transition::Deactivate,
        Transition::UnconfiguredShutdown,
        Transition::InactiveShutdown,
        Transition::ActiveShutdown,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Transition::Configure => "configure",
            Transition::Cleanup => "cleanup",
            Transition::Activate => "activate",
            Transition::Deactivate => "deactivate",
            Transition::UnconfiguredShutdown | Transition::InactiveShutdown | Transition::ActiveShutdown => "shutdown",
        }
    }

    pub fn id(self) -> u8 {
        self as u8
    }

    /// The primary state it leaves from and the transition state it passes through.
    fn path(self) -> (State, State) {
        match self {
            Transition::Configure => (State::Unconfigured, State::Configuring),
            Transition::Cleanup => (State::Inactive, State::CleaningUp),
            Transition::Activate => (State::Inactive, State::Activating),
            Transition::Deactivate => (State::Active, State::Deactivating),
            Transition::UnconfiguredShutdown => (State::Unconfigured, State::ShuttingDown),
            Transition::InactiveShutdown => (State::Inactive, State::ShuttingDown),
            Transition::ActiveShutdown => (State::Active, State::ShuttingDown),
        }
    }

    pub fn start(self) -> State {
        self.path().0
    }

    /// The first edge: from the primary state into the transition state.
    pub fn edge(self) -> Edge {
        let (start, goal) = self.path();
        Edge { id: self.id(), label: self.label(), start, goal }
    }

    /// The second edge: out of the transition state, by how the callback ended.
    pub fn ending(self, outcome: Outcome) -> Edge {
        leaving(self.path().1, outcome).expect("every transition state has its three endings")
    }
}

/// The edge out of transition state `from` for `outcome` (rcl_lifecycle's on_*_success,
/// failure and error transitions); None from a primary state.
fn leaving(from: State, outcome: Outcome) -> Option<Edge> {
    // a failure returns to where the transition started; an error goes to error processing
    let (base, failed_to) = match from {
        State::Configuring => (10, State::Unconfigured),
        State::CleaningUp => (20, State::Inactive),
        State::Activating => (30, State::Inactive),
        State::Deactivating => (40, State::Active),
        State::ShuttingDown => (50, State::Finalized),
        State::ErrorProcessing => (60, State::Finalized),
        _ => return None,
    };
    let succeeded_to = match from {
        State::Configuring | State::Deactivating => State::Inactive,
        State::CleaningUp | State::ErrorProcessing => State::Unconfigured,
        State::Activating => State::Active,
        _ => State::Finalized,
    };
    let errored_to = if from == State::ErrorProcessing { State::Finalized } else { State::ErrorProcessing };
    Some(match outcome {
        Outcome::Success => Edge { id: base, label: "transition_success", start: from, goal: succeeded_to },
        Outcome::Failure => Edge { id: base + 1, label: "transition_failure", start: from, goal: failed_to },
        Outcome::Error => Edge { id: base + 2, label: "transition_error", start: from, goal: errored_to },
    })
}

/// The transition a `ChangeState` request asks for in `state`. As rclcpp's change_state, a
/// label, when given, wins over the id; `shutdown` is the one of the current state.
pub fn requested(state: State, id: u8, label: &str) -> Result<Transition, String> {
    let label = label.trim();
    let (chosen, described) = if label.is_empty() {
        (Transition::ALL.into_iter().find(|t| t.id() == id), format!("transition {id}"))
    } else {
        (Transition::ALL.into_iter().find(|t| t.label() == label && t.start() == state), format!("transition `{label}`"))
    };
    let transition = chosen.ok_or_else(|| format!("{described} does not exist from state {}", state.label()))?;
    if transition.start() != state {
        return Err(format!("{described} ({}) starts from {}, not from {}", transition.label(), transition.start().label(), state.label()));
    }
    Ok(transition)
}

/// The transitions available from `state`, for `get_available_transitions`.
pub fn available(state: State) -> Vec<Edge> {
    graph().into_iter().filter(|e| e.start == state).collect()
}

/// Every edge of the graph, for `get_transition_graph`: the primary transitions, then each
/// transition state's three endings.
pub fn graph() -> Vec<Edge> {
    let primary = Transition::ALL.into_iter().map(Transition::edge);
    let endings = State::ALL
        .into_iter()
        .flat_map(|s| [Outcome::Success, Outcome::Failure, Outcome::Error].into_iter().filter_map(move |o| leaving(s, o)));
    primary.chain(endings).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Walks a transition with a successful callback, as the node does.
    fn walk(state: State, id: u8, label: &str) -> State {
        let t = requested(state, id, label).unwrap();
        let (first, second) = (t.edge(), t.ending(Outcome::Success));
        assert_eq!((first.start, first.goal, second.start), (state, t.path().1, t.path().1));
        second.goal
    }

    #[test]
    fn the_managed_node_cycle_goes_as_nav2_drives_it() {
        let mut state = State::Unconfigured;
        for (id, label, to) in
            [(1, "", State::Inactive), (3, "", State::Active), (0, "deactivate", State::Inactive), (2, "", State::Unconfigured)]
        {
            state = walk(state, id, label);
            assert_eq!(state, to);
        }
        assert_eq!(requested(State::Active, 0, "shutdown").unwrap(), Transition::ActiveShutdown);
        assert_eq!(walk(State::Active, 0, "shutdown"), State::Finalized);
        let from_inactive: Vec<u8> = available(State::Inactive).iter().map(|e| e.id).collect();
        assert_eq!(from_inactive, [2, 3, 6]);
    }

    #[test]
    fn a_label_wins_over_the_id_as_in_rclcpp() {
        assert_eq!(requested(State::Unconfigured, 3, "configure").unwrap(), Transition::Configure);
        assert!(requested(State::Unconfigured, 1, "activate").is_err());
    }

    #[test]
    fn a_failed_callback_returns_to_the_start_and_an_error_goes_to_error_processing() {
        let configure = Transition::Configure;
        assert_eq!(
            configure.ending(Outcome::Failure),
            Edge { id: 11, label: "transition_failure", start: State::Configuring, goal: State::Unconfigured }
        );
        assert_eq!(configure.ending(Outcome::Error).goal, State::ErrorProcessing);
        assert_eq!(Transition::Deactivate.ending(Outcome::Failure).goal, State::Active);
    }

    /// rcl_lifecycle's default graph: 7 primary transitions and 3 endings of each of the 6
    /// transition states, ids unique.
    #[test]
    fn the_graph_is_rcl_lifecycles_default() {
        let edges = graph();
        assert_eq!(edges.len(), 25);
        let mut ids: Vec<u8> = edges.iter().map(|e| e.id).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), 25);
        let error_processing: Vec<(u8, State)> =
            edges.iter().filter(|e| e.start == State::ErrorProcessing).map(|e| (e.id, e.goal)).collect();
        assert_eq!(error_processing, [(60, State::Unconfigured), (61, State::Finalized), (62, State::Finalized)]);
        assert_eq!(available(State::Finalized), []);
    }

    #[test]
    fn a_transition_from_the_wrong_state_is_refused_with_the_reason() {
        let e = requested(State::Unconfigured, 3, "").unwrap_err();
        assert!(e.contains("activate") && e.contains("inactive") && e.contains("unconfigured"), "{e}");
        assert!(requested(State::Active, 0, "configure").unwrap_err().contains("configure"));
        assert!(requested(State::Active, 42, "").unwrap_err().contains("42"));
        assert!(requested(State::Finalized, 0, "shutdown").is_err());
    }
}
