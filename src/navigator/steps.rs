//! The paper's action space (forward 0.3 m, turn 30 degrees), shared by the simulator, which
//! takes whole steps, and the node, which counts the steps a measured pose track is worth.

use serde::{Deserialize, Serialize};

/// How far one forward step goes and how far one turn turns.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepModel {
    /// Metres per forward step (the paper: 0.3).
    pub forward_step: f64,
    /// Degrees per turn (the paper: 30).
    pub turn_step_deg: f64,
}

impl Default for StepModel {
    fn default() -> Self {
        StepModel { forward_step: 0.3, turn_step_deg: 30.0 }
    }
}

impl StepModel {
    /// Whole turns needed to turn by `radians` either way.
    pub fn turns_for(&self, radians: f64) -> u32 {
        // a hair below a whole number of turns is that number, not one more
        (radians.abs() / self.turn_step_deg.to_radians() - 1e-9).ceil().max(0.0) as u32
    }

    /// Turns in a full look around on the spot.
    pub fn turns_all_round(&self) -> u32 {
        (360.0 / self.turn_step_deg).round() as u32
    }

    /// The steps a measured motion is worth: the distance over the forward step plus the
    /// turning over the turn step (fractional, as a pose track moves continuously).
    pub fn steps_for_motion(&self, moved: f64, turned_radians: f64) -> f64 {
        moved / self.forward_step + turned_radians.abs() / self.turn_step_deg.to_radians()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_and_motion_count_in_the_papers_steps() {
        let steps = StepModel::default();
        assert_eq!(steps.turns_for(90f64.to_radians()), 3);
        assert_eq!(steps.turns_for(-91f64.to_radians()), 4);
        assert_eq!(steps.turns_for(0.0), 0);
        assert_eq!(steps.turns_all_round(), 12);
        assert!((steps.steps_for_motion(0.9, 60f64.to_radians()) - 5.0).abs() < 1e-9);
    }
}
