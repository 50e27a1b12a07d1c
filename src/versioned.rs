//! The header every srgnav JSON file starts with: `{"format": "...", "version": N, ...}`.
//! Checked before the body, so feeding one kind of file where another is expected says so,
//! instead of complaining about a missing field.
//!
//! Model files (the model, the RCN) are also checked: they carry the SHA-256 of their body.

use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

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

/// The ways loading a model can fail.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelErrorKind {
    /// The file could not be read.
    Io,
    /// Not JSON, or not the model schema.
    Syntax,
    /// Another kind of file, or another format version.
    Format,
    /// The checksum does not match: the file was damaged or edited.
    Checksum,
    /// Labels, embeddings and SRG do not agree.
    Inconsistent,
}

/// What is inconsistent in a model's contents (labels, shapes, counts or numbers), found by
/// its `check`; a file that loads with one is refused as [`ModelErrorKind::Inconsistent`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct Inconsistency(pub String);

#[derive(Debug, thiserror::Error)]
#[error("model file {}: {problem}", path.display())]
pub struct ModelError {
    pub path: PathBuf,
    pub kind: ModelErrorKind,
    pub problem: String,
}

impl ModelError {
    pub fn kind(&self) -> ModelErrorKind {
        self.kind
    }
}

#[derive(Serialize, Deserialize)]
struct ModelFile<M> {
    format: String,
    version: u32,
    sha256: String,
    model: M,
}

/// Writes `body` as a checked file: `{"format", "version", "sha256", "model": body}`, the
/// digest taken over the exact text of `model`.
pub(crate) fn save_checked<T: Serialize>(path: &Path, format: &str, version: u32, body: &T) -> std::io::Result<()> {
    let body = serde_json::to_string(body).expect("model files always serialise");
    let file = ModelFile {
        format: format.to_owned(),
        version,
        sha256: hex(&Sha256::digest(body.as_bytes())),
        model: RawValue::from_string(body).expect("serde_json wrote valid JSON"),
    };
    std::fs::write(path, serde_json::to_string(&file).expect("model files always serialise"))
}

/// Reads a file written by [`save_checked`], refusing other formats, versions and damage.
pub(crate) fn load_checked<T: serde::de::DeserializeOwned>(path: &Path, format: &str, version: u32) -> Result<T, ModelError> {
    let fail = |kind, problem: String| ModelError { path: path.to_owned(), kind, problem };
    let text = std::fs::read_to_string(path).map_err(|e| fail(ModelErrorKind::Io, e.to_string()))?;
    let syntax = |e: serde_json::Error| fail(ModelErrorKind::Syntax, format!("{}: {e}", syntax_place(&e)));
    check_header(&text, format, version).map_err(|(place, problem)| {
        let kind = if place.starts_with("line") { ModelErrorKind::Syntax } else { ModelErrorKind::Format };
        fail(kind, format!("{place}: {problem}"))
    })?;
    let file: ModelFile<Box<RawValue>> = serde_json::from_str(&text).map_err(syntax)?;
    if hex(&Sha256::digest(file.model.get().as_bytes())) != file.sha256 {
        return Err(fail(ModelErrorKind::Checksum, "checksum mismatch: the file is damaged or was edited by hand".into()));
    }
    serde_json::from_str(file.model.get()).map_err(syntax)
}

/// SHA-256 of a file's bytes, hex, for recording training inputs.
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    Ok(hex(&Sha256::digest(std::fs::read(path)?)))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}
