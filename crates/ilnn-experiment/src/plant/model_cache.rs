//! The MuJoCo model of an experiment, compiled once: every plant instance an experiment makes (the one that
//! runs, and as models: the gain choice a baseline's feedback follows, computed torque's exact model, the
//! ILNN's nominal along a task-space path) is a copy of it (`mj_copyModel`, the same arrays bit for bit),
//! not a new parse of the file.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use ilnn_mujoco::mujoco_rs::prelude::MjModel;
use ilnn_mujoco::{ModelSource, MujocoError, MujocoPlantOptions, load_model_for};

/// What the model was compiled from: the file and the options that shape it.
type Key = (PathBuf, String);

/// A shared, lazily compiled model (cloning the cache shares it).
#[derive(Clone, Default)]
pub struct ModelCache {
    model: Arc<Mutex<Option<(Key, MjModel)>>>,
    loads: Arc<AtomicUsize>,
}

impl std::fmt::Debug for ModelCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ModelCache({} loads)", self.loads())
    }
}

impl ModelCache {
    /// A copy of the model of `path` with `opts`, compiled on first use (and again only if the file or the
    /// options asked for differ from the cached one's).
    pub fn model(&self, path: &Path, opts: &MujocoPlantOptions) -> Result<MjModel, MujocoError> {
        let key: Key = (path.to_path_buf(), format!("{opts:?}"));
        let mut cached = self.model.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((k, m)) = cached.as_ref()
            && *k == key
        {
            return Ok(m.clone());
        }
        let m = load_model_for(&ModelSource::Path(path.to_path_buf()), opts)?;
        self.loads.fetch_add(1, Ordering::Relaxed);
        *cached = Some((key, m.clone()));
        Ok(m)
    }

    /// How many times the model file was compiled.
    pub fn loads(&self) -> usize {
        self.loads.load(Ordering::Relaxed)
    }
}
