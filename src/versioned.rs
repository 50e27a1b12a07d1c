//! The header every srgnav JSON file starts with: `{"format": "...", "version": N, ...}`.
//! Checked before the body, so feeding one kind of file where another is expected says so,
//! instead of complaining about a missing field.

use serde::Deserialize;

/// `(place, problem)` of a header that is not the expected one.
pub(crate) type HeaderError = (String, String);

pub(crate) fn check_header(text: &str, format: &str, version: u32) -> Result<(), HeaderError> {
    #[derive(Deserialize)]
    struct Header {
        format: Option<String>,
        version: Option<u32>,
    }
    let header: Header = serde_json::from_str(text).map_err(|e| (syntax_place(&e), e.to_string()))?;
    match header.format.as_deref() {
        Some(f) if f == format => {}
        Some(other) => return Err(("format".into(), format!("is `{other}`, expected `{format}`"))),
        None => return Err(("format".into(), format!("is missing (expected `{format}`)"))),
    }
    match header.version {
        Some(v) if v == version => Ok(()),
        Some(v) => Err(("version".into(), format!("is {v}, this build reads version {version}"))),
        None => Err(("version".into(), "is missing".into())),
    }
}

/// `line L, column C` of a JSON syntax or schema error.
pub(crate) fn syntax_place(e: &serde_json::Error) -> String {
    format!("line {}, column {}", e.line(), e.column())
}
