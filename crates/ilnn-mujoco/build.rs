//! Build script of ilnn-mujoco, shared by every package of the workspace whose tests, examples or binaries
//! link MuJoCo (they name this file as their `build` script).
//!
//! mujoco-rs links `libmujoco.so` from `MUJOCO_DYNAMIC_LINK_DIR` (set in `.cargo/config.toml`), but a
//! shared library also has to be found at run time. Link arguments do not reach dependent packages, so
//! each such package embeds the rpath itself by naming this file as its `build` script.
//!
//! Two run paths: `$ORIGIN/../lib` (a relocatable tree, `bin/ilnn` beside `lib/libmujoco.so.*`, as
//! `make dist` packs it, setting the run path to that one alone) and the provisioned folder itself, for
//! binaries and tests run in the checkout.
fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    println!("cargo::rustc-link-arg=-Wl,-rpath,$ORIGIN/../lib");
    if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
}
