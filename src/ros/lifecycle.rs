//! The managed-node state machine of ROS 2 (`lifecycle_msgs`), as Nav2's lifecycle manager
//! drives it: unconfigured -> (configure) inactive -> (activate) active, and back with
//! deactivate and cleanup; shutdown from any of them to finalized. ros2-client has none; the
//! services that carry it are in `run`.

/// A primary state, with `lifecycle_msgs/State`'s id.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Unconfigured = 1,
    Inactive = 2,
    Active = 3,
    Finalized = 4,
}

impl State {
    pub fn label(self) -> &'static str {
        match self {
            State::Unconfigured => "unconfigured",
            State::Inactive => "inactive",
            State::Active => "active",
            State::Finalized => "finalized",
        }
    }

    pub fn id(self) -> u8 {
        self as u8
    }
}

/// A transition, with `lifecycle_msgs/Transition`'s id.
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

impl Transition {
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

    /// The state it leaves from and the state it ends in, when it succeeds.
    pub fn between(self) -> (State, State) {
        match self {
            Transition::Configure => (State::Unconfigured, State::Inactive),
            Transition::Cleanup => (State::Inactive, State::Unconfigured),
            Transition::Activate => (State::Inactive, State::Active),
            Transition::Deactivate => (State::Active, State::Inactive),
            Transition::UnconfiguredShutdown => (State::Unconfigured, State::Finalized),
            Transition::InactiveShutdown => (State::Inactive, State::Finalized),
            Transition::ActiveShutdown => (State::Active, State::Finalized),
        }
    }

    const ALL: [Transition; 7] = [
        Transition::Configure,
        Transition::Cleanup,
        Transition::Activate,
        Transition::Deactivate,
        Transition::UnconfiguredShutdown,
        Transition::InactiveShutdown,
        Transition::ActiveShutdown,
    ];
}

/// The transition a `ChangeState` request asks for in `state`: by id, or, with id 0, by
/// label (as `ros2 lifecycle set` and rclcpp accept both). Shutdown by label is the one of
/// the current state.
pub fn requested(state: State, id: u8, label: &str) -> Result<Transition, String> {
    let label = label.trim();
    let chosen = if id != 0 {
        Transition::ALL.into_iter().find(|t| t.id() == id)
    } else {
        Transition::ALL.into_iter().find(|t| t.label() == label && t.between().0 == state)
    };
    let described = if id != 0 { format!("transition {id}") } else { format!("transition `{label}`") };
    let transition = chosen.ok_or_else(|| format!("{described} does not exist from state {}", state.label()))?;
    if transition.between().0 != state {
        return Err(format!(
            "{described} ({}) starts from {}, not from {}",
            transition.label(),
            transition.between().0.label(),
            state.label()
        ));
    }
    Ok(transition)
}

/// The transitions available from `state`, for `get_available_transitions`.
pub fn available(state: State) -> Vec<Transition> {
    Transition::ALL.into_iter().filter(|t| t.between().0 == state).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_managed_node_cycle_goes_as_nav2_drives_it() {
        let mut state = State::Unconfigured;
        for (id, label, to) in
            [(1, "", State::Inactive), (3, "", State::Active), (0, "deactivate", State::Inactive), (2, "", State::Unconfigured)]
        {
            let t = requested(state, id, label).unwrap();
            assert_eq!(t.between().0, state);
            state = t.between().1;
            assert_eq!(state, to);
        }
        assert_eq!(requested(State::Active, 0, "shutdown").unwrap(), Transition::ActiveShutdown);
        assert_eq!(available(State::Inactive), [Transition::Cleanup, Transition::Activate, Transition::InactiveShutdown]);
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
