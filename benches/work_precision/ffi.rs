//! C ABI of the benchmark scenes, so SciPy (`benches/work_precision.py`, via ctypes) integrates
//! the very same compiled right-hand side and Jacobian as the Rust solvers. Built as the cdylib
//! example `work_precision_ffi`:
//! `cargo build --release --example work_precision_ffi` →
//! `target/release/examples/libwork_precision_ffi.so`.

#[path = "scenes.rs"]
mod scenes;

use chargedgas::ode::OdeSystem;
use scenes::{Scene, N};

fn scene(index: u32) -> Option<Scene> {
    Scene::ALL.get(index as usize).copied()
}

/// Number of scenes; scene `i` is `Scene::ALL[i]` (names and data in `scenes.csv`).
#[no_mangle]
pub extern "C" fn wp_scene_count() -> u32 {
    Scene::ALL.len() as u32
}

/// dy = f(t, y) of scene `index`. Returns 0 on success, 1 if y is outside the scene's domain
/// or f is non-finite (dy is then NaN), 2 for an unknown scene.
///
/// # Safety
/// `y` must point to N readable and `dy` to N writable f64.
#[no_mangle]
pub unsafe extern "C" fn wp_rhs(index: u32, t: f64, y: *const f64, dy: *mut f64) -> i32 {
    let Some(scene) = scene(index) else { return 2 };
    // SAFETY: the caller guarantees N valid f64 behind each pointer.
    let (y, dy) = unsafe { (&*(y as *const [f64; N]), &mut *(dy as *mut [f64; N])) };
    match scene.rhs(t, y) {
        Ok(f) if f.iter().all(|v| v.is_finite()) => {
            *dy = f;
            0
        }
        _ => {
            *dy = [f64::NAN; N];
            1
        }
    }
}

/// The N×N Jacobian (row-major) of scene `index` at (t, y), as the Rust integrator computes it
/// (the trait's finite-difference default unless the scene overrides it). Returns as `wp_rhs`.
///
/// # Safety
/// `y` must point to N readable and `jac` to N·N writable f64.
#[no_mangle]
pub unsafe extern "C" fn wp_jac(index: u32, t: f64, y: *const f64, jac: *mut f64) -> i32 {
    let Some(scene) = scene(index) else { return 2 };
    // SAFETY: the caller guarantees N (resp. N·N) valid f64 behind the pointers.
    let (y, jac) = unsafe { (&*(y as *const [f64; N]), &mut *(jac as *mut [[f64; N]; N])) };
    match scene.rhs(t, y).and_then(|f0| scene.jacobian(t, y, &f0)) {
        Ok(j) if j.iter().flatten().all(|v| v.is_finite()) => {
            *jac = j;
            0
        }
        _ => {
            *jac = [[f64::NAN; N]; N];
            1
        }
    }
}
