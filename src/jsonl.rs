//! JSON-lines files (trajectories, episodes, results): one JSON object per line.

use serde::Serialize;
use serde::de::DeserializeOwned;
use std::io::{BufRead, Write};
use std::path::Path;

/// Writes one JSON object per line.
pub(crate) fn write<T: Serialize>(path: &Path, items: &[T]) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    for item in items {
        serde_json::to_writer(&mut out, item)?;
        out.write_all(b"\n")?;
    }
    out.flush()
}

/// Reads a JSON-lines file, blank lines allowed, passing each item through `check`.
/// Errors are `(place, problem)`: `file` or `line N`.
pub(crate) fn read<T: DeserializeOwned>(path: &Path, check: impl Fn(&T) -> Result<(), String>) -> Result<Vec<T>, (String, String)> {
    let file = std::fs::File::open(path).map_err(|e| ("file".to_string(), e.to_string()))?;
    let mut out = Vec::new();
    for (i, line) in std::io::BufReader::new(file).lines().enumerate() {
        let place = || format!("line {}", i + 1);
        let line = line.map_err(|e| (place(), e.to_string()))?;
        if line.trim().is_empty() {
            continue;
        }
        let item: T = serde_json::from_str(&line).map_err(|e| (place(), e.to_string()))?;
        check(&item).map_err(|problem| (place(), problem))?;
        out.push(item);
    }
    Ok(out)
}
