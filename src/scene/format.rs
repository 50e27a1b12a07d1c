//! The versioned JSON scene file (`docs/scene-format.md`).

use super::{Scene, SceneError};
use crate::versioned::{check_header, syntax_place};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Value of the file's `format` field.
pub const SCENE_FORMAT: &str = "srgnav-scene";
/// The version this build writes and reads.
pub const SCENE_FORMAT_VERSION: u32 = 1;

/// Why a scene file could not be loaded: the file, where in it, and what is wrong.
#[derive(Debug, thiserror::Error)]
#[error("scene file {}: {place}: {problem}", path.display())]
pub struct SceneLoadError {
    pub path: PathBuf,
    /// `line L, column C` for syntax errors, a field path such as `objects[3].region` otherwise.
    pub place: String,
    pub problem: String,
}

#[derive(Serialize)]
struct FileOut<'a> {
    format: &'static str,
    version: u32,
    #[serde(flatten)]
    scene: &'a Scene,
}

impl Scene {
    /// The scene as the versioned JSON document.
    pub fn to_json(&self) -> String {
        let file = FileOut { format: SCENE_FORMAT, version: SCENE_FORMAT_VERSION, scene: self };
        serde_json::to_string_pretty(&file).expect("a scene always serialises")
    }

    /// Parses and validates a scene document; `path` only names it in errors.
    pub fn from_json(text: &str, path: &Path) -> Result<Scene, SceneLoadError> {
        let error = |place: String, problem: String| SceneLoadError { path: path.to_owned(), place, problem };
        let syntax = |e: serde_json::Error| error(syntax_place(&e), e.to_string());
        check_header(text, SCENE_FORMAT, SCENE_FORMAT_VERSION).map_err(|(place, problem)| error(place, problem))?;
        let scene: Scene = serde_json::from_str(text).map_err(syntax)?;
        scene.validate().map_err(|SceneError { place, problem }| error(place, problem))?;
        Ok(scene)
    }

    /// Reads a scene file.
    pub fn load(path: &Path) -> Result<Scene, SceneLoadError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneLoadError {
            path: path.to_owned(),
            place: "file".into(),
            problem: e.to_string(),
        })?;
        Scene::from_json(&text, path)
    }

    /// Writes the scene file.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        std::fs::write(path, self.to_json())
    }
}

/// Loads scenes from files and folders (every `*.json` in a folder, by name), in the order given.
pub fn load_scenes(paths: &[PathBuf]) -> Result<Vec<Scene>, SceneLoadError> {
    let mut files = Vec::new();
    for path in paths {
        if path.is_dir() {
            let listing = std::fs::read_dir(path).map_err(|e| SceneLoadError {
                path: path.clone(),
                place: "folder".into(),
                problem: e.to_string(),
            })?;
            let mut inside: Vec<PathBuf> =
                listing.filter_map(|entry| entry.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|e| e == "json")).collect();
            inside.sort();
            if inside.is_empty() {
                return Err(SceneLoadError { path: path.clone(), place: "folder".into(), problem: "holds no .json scene files".into() });
            }
            files.extend(inside);
        } else {
            files.push(path.clone());
        }
    }
    files.iter().map(|f| Scene::load(f)).collect()
}
