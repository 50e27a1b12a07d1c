//! DDS Security (SROS2) settings, resolved as rcl resolves them: `ROS_SECURITY_ENABLE=true`
//! turns security on; the enclave is `ROS_SECURITY_ENCLAVE_OVERRIDE`, else `--enclave`, else
//! `/`; its files are in `$ROS_SECURITY_KEYSTORE/enclaves/<enclave>`. With
//! `ROS_SECURITY_STRATEGY=Enforce` a missing keystore or file stops the node; otherwise (rcl's
//! permissive default) the node runs unsecured and says why. No DDS here: it finds the files,
//! and `run` hands them to ros2-client.

use super::params::SettingsError;
use std::path::{Path, PathBuf};

/// The files an enclave holds, by the names `ros2 security` gives them.
pub const ENCLAVE_FILES: [&str; 6] =
    ["identity_ca.cert.pem", "cert.pem", "key.pem", "permissions_ca.cert.pem", "governance.p7s", "permissions.p7s"];

/// How the node joins the domain.
#[derive(Clone, Debug, PartialEq)]
pub enum Security {
    /// Security is not asked for.
    Off,
    /// Asked for, but the permissive strategy runs without it, for this reason.
    Unsecured(String),
    /// Secured with this enclave's files.
    Enclave(PathBuf),
}

/// The node's security from the environment (`env` looks a variable up) and `--enclave`.
pub fn resolve(env: impl Fn(&str) -> Option<String>, enclave_arg: Option<&str>) -> Result<Security, SettingsError> {
    if env("ROS_SECURITY_ENABLE").as_deref() != Some("true") {
        return Ok(Security::Off);
    }
    let enforce = env("ROS_SECURITY_STRATEGY").as_deref() == Some("Enforce");
    let problem = |why: String| {
        if enforce {
            Err(SettingsError::Argument(format!("{why} (ROS_SECURITY_STRATEGY is Enforce)")))
        } else {
            Ok(Security::Unsecured(why))
        }
    };
    let Some(keystore) = env("ROS_SECURITY_KEYSTORE").filter(|k| !k.is_empty()) else {
        return problem("ROS_SECURITY_ENABLE is true but ROS_SECURITY_KEYSTORE is not set".into());
    };
    let enclave = env("ROS_SECURITY_ENCLAVE_OVERRIDE").filter(|e| !e.is_empty()).or(enclave_arg.map(str::to_owned));
    let enclave = enclave.unwrap_or_else(|| "/".into());
    if !enclave.starts_with('/') || enclave.split('/').any(|part| part == "..") {
        return Err(SettingsError::Argument(format!(
            "enclave `{enclave}` must be an absolute name like /srgnav/srgnav_node, without `..`"
        )));
    }
    let dir = Path::new(&keystore).join("enclaves").join(enclave.trim_start_matches('/'));
    match ENCLAVE_FILES.iter().map(|f| dir.join(f)).find(|f| !f.is_file()) {
        Some(missing) => problem(format!("enclave `{enclave}` lacks {}", missing.display())),
        None => Ok(Security::Enclave(dir)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env(vars: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let vars: HashMap<String, String> = vars.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        move |k| vars.get(k).cloned()
    }

    #[test]
    fn the_enclave_is_found_as_rcl_finds_it() {
        let keystore = tempfile::tempdir().unwrap();
        let dir = keystore.path().join("enclaves/srgnav/node");
        std::fs::create_dir_all(&dir).unwrap();
        for f in ENCLAVE_FILES {
            std::fs::write(dir.join(f), "x").unwrap();
        }
        let ks = keystore.path().to_str().unwrap();
        assert_eq!(resolve(env(&[]), Some("/srgnav/node")).unwrap(), Security::Off, "not asked for");
        let on = [("ROS_SECURITY_ENABLE", "true"), ("ROS_SECURITY_KEYSTORE", ks)];
        assert_eq!(resolve(env(&on), Some("/srgnav/node")).unwrap(), Security::Enclave(dir.clone()));
        let overridden = [on[0], on[1], ("ROS_SECURITY_ENCLAVE_OVERRIDE", "/srgnav/node")];
        assert_eq!(resolve(env(&overridden), Some("/elsewhere")).unwrap(), Security::Enclave(dir.clone()));
        // the root enclave has no files here: permissive runs unsecured, saying why; Enforce stops
        assert!(matches!(resolve(env(&on), None).unwrap(), Security::Unsecured(why) if why.contains("identity_ca.cert.pem")));
        let enforce = [on[0], on[1], ("ROS_SECURITY_STRATEGY", "Enforce")];
        let error = resolve(env(&enforce), None).unwrap_err().to_string();
        assert!(error.contains("enclave `/` lacks") && error.contains("Enforce"), "{error}");
        let no_keystore = [on[0], ("ROS_SECURITY_STRATEGY", "Enforce")];
        assert!(resolve(env(&no_keystore), None).unwrap_err().to_string().contains("ROS_SECURITY_KEYSTORE"));
        assert!(resolve(env(&on), Some("/../../etc")).is_err(), "no way out of the keystore");
    }
}
