//! `ilnn render <dir> --trial N` (cargo feature `render`): PNG frames of the arm following the reference,
//! through MuJoCo's offscreen renderer (EGL, headless on Mesa's software renderer; shadows and multisampling
//! off), and an animated GIF. The arm is posed from the trial's trace (`trace_*.csv` of a run folder); the
//! desired tip path is not drawn, the reference is in `tracking.svg`. The scene is the model as it runs
//! (its `[plant] actuators`), with a light and a floor added where it has none
//! (`ilnn_mujoco::load_scene`); without a camera named `side`, a free camera looks at the model's centre
//! from 2.2 times its extent.

use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow, bail};
use ilnn_mujoco::mujoco_rs::prelude::*;
use ilnn_mujoco::mujoco_rs::renderer::MjRenderer;
use ilnn_mujoco::{ModelSource, controlled_joints, load_scene};

use ilnn_experiment::plumbing::read_checkpoint;

/// Arguments of `ilnn render`.
pub struct RenderArgs {
    /// A run folder.
    pub dir: PathBuf,
    /// The trial to render (its trace must have been kept).
    pub trial: usize,
    /// Frames folder (default `<dir>/frames_<trial>`).
    pub out: Option<PathBuf>,
    /// Frames per second of simulated time.
    pub fps: f64,
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
}

fn trace_file(dir: &Path, trial: usize, trials: usize) -> anyhow::Result<PathBuf> {
    let mut names = vec![ilnn_experiment::run_folder::trace(trial)];
    if trial == 0 {
        names.push(ilnn_experiment::run_folder::TRACE_FIRST.into());
    }
    if trial + 1 == trials {
        names.push(ilnn_experiment::run_folder::TRACE_LAST.into());
    }
    names.iter().map(|n| dir.join(n)).find(|p| p.is_file()).ok_or_else(|| {
        anyhow!(
            "trial {trial} has no trace in `{}`; run with `[output] traces = \"all\"` to keep every trial",
            dir.display()
        )
    })
}

/// Render the frames and the GIF.
pub fn render(args: &RenderArgs) -> anyhow::Result<()> {
    // The run folder as `resume` reads it: the checkpoint checked, the experiment's paths from the folder.
    let (cp, le, _) = read_checkpoint(&args.dir, None)?;
    let trace = trace_file(&args.dir, args.trial, cp.stats.trials)?;
    let opts = &le.exp.plant.options;
    let mut model = load_scene(&ModelSource::Path(le.model_path()), &le.plant_options())?;
    let joints = controlled_joints(&model, opts.joints.as_deref())?;
    // Speed: no shadows, no multisampling; the offscreen buffer holds the image.
    {
        let vis = model.vis_mut();
        vis.quality.shadowsize = 0;
        vis.quality.offsamples = 0;
        vis.global.offwidth = vis.global.offwidth.max(args.width as i32);
        vis.global.offheight = vis.global.offheight.max(args.height as i32);
    }
    let mut data = model.make_data();
    let poses = Poses::read(&trace, &le, joints.iter().map(|j| j.qpos_adr).collect())?;
    let period = le.exp.plant.options.control_period.unwrap_or(model.opt().timestep);
    let every = ((1.0 / args.fps) / period).round().max(1.0) as usize;
    let camera = match model.name_to_id(MjtObjBase::mjOBJ_CAMERA, "side") {
        Some(id) => MjvCamera::new_fixed(id),
        None => framing_camera(&model, &mut data, &poses, every)?,
    };
    let mut renderer =
        MjRenderer::builder().width(args.width).height(args.height).camera(camera).build(&model).map_err(|e| {
            anyhow!(
                "cannot start the offscreen renderer ({e}); it needs EGL (Debian: libegl1 libegl-mesa0 libgl1-mesa-dri)"
            )
        })?;
    let out = args.out.clone().unwrap_or_else(|| args.dir.join(format!("frames_{}", args.trial)));
    std::fs::create_dir_all(&out)?;
    let (w, h) = (args.width as u16, args.height as u16);
    let gif_tmp = out.join(".trial.gif.tmp");
    let mut gif = gif::Encoder::new(std::fs::File::create(&gif_tmp)?, w, h, &[])?;
    gif.set_repeat(gif::Repeat::Infinite)?;
    let mut frames = 0;
    for k in (0..poses.rows.len()).step_by(every) {
        poses.pose(&mut data, k)?;
        renderer.sync_data(&mut data)?;
        renderer.render()?;
        renderer.save_rgb(out.join(format!("frame_{frames:04}.png")))?;
        let rgb = renderer.rgb_flat().ok_or_else(|| anyhow!("the renderer produced no image"))?;
        let mut frame = gif::Frame::from_rgb_speed(w, h, rgb, 10);
        frame.delay = (100.0 * every as f64 * period).round() as u16;
        gif.write_frame(&frame)?;
        frames += 1;
    }
    drop(gif);
    std::fs::rename(&gif_tmp, out.join("trial.gif"))?;
    println!("{frames} frames of trial {} -> {} (and trial.gif)", args.trial, out.display());
    Ok(())
}

/// The joint positions of a trace, one row per sample, and where they go in `qpos`.
struct Poses {
    trace: PathBuf,
    rows: Vec<csv::StringRecord>,
    /// The trace's column of each controlled joint.
    cols: Vec<usize>,
    /// Each controlled joint's `qpos` address.
    qpos: Vec<usize>,
}

impl Poses {
    /// Read `trace`: the joint positions are `q*` in joint space; in task space the state after the tracked
    /// `[p; ṗ]`, whose first columns are the joints' `q`.
    fn read(trace: &Path, le: &ilnn_experiment::LoadedExperiment, qpos: Vec<usize>) -> anyhow::Result<Self> {
        let mut rdr = csv::Reader::from_path(trace)?;
        let header = rdr.headers()?.clone();
        let column = |j: usize| match le.tracked() {
            ilnn_experiment::Tracked::Joints => format!("q{j}"),
            ilnn_experiment::Tracked::Task | ilnn_experiment::Tracked::Pose => format!("state{j}"),
        };
        let cols: Vec<usize> = (0..qpos.len())
            .map(|j| {
                header
                    .iter()
                    .position(|h| h == column(j))
                    .ok_or_else(|| anyhow!("`{}` has no column {}", trace.display(), column(j)))
            })
            .collect::<anyhow::Result<_>>()?;
        let rows: Vec<csv::StringRecord> = rdr.records().collect::<Result<_, _>>()?;
        if rows.is_empty() {
            bail!("`{}` is empty", trace.display());
        }
        Ok(Self { trace: trace.to_path_buf(), rows, cols, qpos })
    }

    /// Pose `data` at row `k` (and run the forward kinematics).
    fn pose(&self, data: &mut MjData<&MjModel>, k: usize) -> anyhow::Result<()> {
        for (&adr, &c) in self.qpos.iter().zip(&self.cols) {
            data.qpos_mut()[adr] =
                self.rows[k][c].parse().with_context(|| format!("row {k} of `{}`", self.trace.display()))?;
        }
        data.forward();
        Ok(())
    }
}

/// A free camera framing the bodies' positions over the rendered frames (not qpos0, which may be far from
/// the motion): it looks at the centre of their box from 1.6 times its diagonal (at least half the model's
/// extent).
fn framing_camera(
    model: &MjModel,
    data: &mut MjData<&MjModel>,
    poses: &Poses,
    every: usize,
) -> anyhow::Result<MjvCamera> {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for k in (0..poses.rows.len()).step_by(every) {
        poses.pose(data, k)?;
        for b in 1..model.ffi().nbody as usize {
            let p = data.xpos()[b];
            for i in 0..3 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
    }
    let mut c = MjvCamera::new_free(model);
    let diag = (0..3).map(|i| (hi[i] - lo[i]).powi(2)).sum::<f64>().sqrt();
    c.lookat = std::array::from_fn(|i| 0.5 * (lo[i] + hi[i]));
    c.distance = (1.6 * diag).max(0.5 * model.ffi().stat.extent);
    c.azimuth = 135.0;
    c.elevation = -20.0;
    Ok(c)
}
