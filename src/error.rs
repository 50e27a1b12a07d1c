//! The error every settings check returns: which setting, and what is wrong with it.

/// A setting outside its range, named by its path (`max_distance`, `frontier.min_size`,
/// `sim.forward_step`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{name} {problem}")]
pub struct ParamError {
    pub name: String,
    pub problem: String,
}

impl ParamError {
    pub fn new(name: impl Into<String>, problem: impl Into<String>) -> Self {
        ParamError { name: name.into(), problem: problem.into() }
    }

    /// The same error one section down: `frontier` over `min_size` is `frontier.min_size`.
    pub fn within(self, section: &str) -> Self {
        ParamError { name: format!("{section}.{}", self.name), ..self }
    }

    /// Each value finite and > 0.
    pub fn check_positive(values: &[(&str, f64)]) -> Result<(), ParamError> {
        match values.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            Some((name, v)) => Err(ParamError::new(*name, format!("must be a finite number > 0, got {v}"))),
            None => Ok(()),
        }
    }

    /// Each value at most `limit` (for distances whose squares must stay finite).
    pub fn check_at_most(values: &[(&str, f64)], limit: f64) -> Result<(), ParamError> {
        match values.iter().find(|(_, v)| v.is_nan() || *v > limit) {
            Some((name, v)) => Err(ParamError::new(*name, format!("must be at most {limit}, got {v}"))),
            None => Ok(()),
        }
    }

    /// Each value finite and >= 0.
    pub fn check_non_negative(values: &[(&str, f64)]) -> Result<(), ParamError> {
        match values.iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            Some((name, v)) => Err(ParamError::new(*name, format!("must be a finite number >= 0, got {v}"))),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_value_out_of_range_is_named() {
        let error = ParamError::check_positive(&[("a", 1.0), ("b", 0.0), ("c", f64::NAN)]).unwrap_err();
        assert_eq!(error.to_string(), "b must be a finite number > 0, got 0");
        assert_eq!(ParamError::check_non_negative(&[("a", 0.0), ("b", f64::INFINITY)]).unwrap_err().name, "b");
        assert!(ParamError::check_non_negative(&[("a", 0.0)]).is_ok());
        assert_eq!(error.within("sim").to_string(), "sim.b must be a finite number > 0, got 0");
    }
}
