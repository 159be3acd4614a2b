//! The scene a command runs: a TOML file or the built-in seed tube, with the
//! command line's overrides applied, and its simulation built and prepared.

use crate::failure::Failure;
use sphgas::{Scene, Simulation};
use std::path::{Path, PathBuf};

/// The seed's 1D shock tube, built into the binary: `sphgas watch` without a
/// scene shows it.
pub const BUILTIN_SCENE: &str = include_str!("../../examples/scenes/sod_seed_1d.toml");
/// The file stem the built-in scene would have (names the default output directory).
pub const BUILTIN_STEM: &str = "sod_seed_1d";

/// Where a scene comes from.
#[derive(Clone, Debug)]
pub enum SceneSource {
    File(PathBuf),
    /// [`BUILTIN_SCENE`].
    Builtin,
}

impl SceneSource {
    pub fn from_arg(path: Option<&Path>) -> Self {
        path.map_or(SceneSource::Builtin, |p| SceneSource::File(p.to_path_buf()))
    }

    /// File name without `.toml`: the default output directory is `out/<stem>`.
    pub fn stem(&self) -> String {
        match self {
            SceneSource::File(path) => path
                .file_stem()
                .map_or("scene".into(), |s| s.to_string_lossy().into_owned()),
            SceneSource::Builtin => BUILTIN_STEM.into(),
        }
    }

    /// The scene's text and the directory its relative paths start from.
    pub fn text(&self) -> Result<(String, PathBuf), Failure> {
        match self {
            SceneSource::File(path) => {
                let text = std::fs::read_to_string(path).map_err(|e| Failure {
                    message: format!("{}: {e}", path.display()),
                    bad_input: true,
                })?;
                let dir = path.parent().map_or(PathBuf::from("."), Path::to_path_buf);
                Ok((text, dir))
            }
            SceneSource::Builtin => Ok((BUILTIN_SCENE.into(), PathBuf::from("."))),
        }
    }

    /// Load the scene and apply the command-line overrides.
    pub fn load(&self, particles: Option<usize>, t_end: Option<f64>) -> Result<Scene, Failure> {
        let mut scene = match self {
            SceneSource::File(path) => Scene::from_file(path)?,
            SceneSource::Builtin => Scene::from_toml(BUILTIN_SCENE)?,
        };
        if let Some(n) = particles {
            scene.set_particle_count(n)?;
        }
        if let Some(t) = t_end {
            scene.set_t_end(t)?;
        }
        Ok(scene)
    }
}

/// Build the simulation and prepare it (walls, initial density), so that bad
/// input is reported before anything runs; `watch` rebuilds with it on a restart.
pub fn build_sim(scene: &Scene, threads: usize) -> Result<Box<dyn Simulation>, sphgas::Error> {
    let mut sim = scene.build()?;
    sim.set_threads(threads)?;
    sim.prepare()?;
    Ok(sim)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The built-in 1D tube with `n` particles.
    pub fn small_scene(n: usize) -> Scene {
        SceneSource::Builtin.load(Some(n), None).unwrap()
    }

    /// The example scene `name` of examples/scenes, as its file has it.
    pub fn example(name: &str) -> SceneSource {
        SceneSource::File(
            Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../examples/scenes/{name}.toml")),
        )
    }
}
