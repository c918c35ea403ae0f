//! C ABI of the benchmark scenes, so SciPy (`benches/work_precision.py`, via ctypes) integrates
//! the very same compiled right-hand side and Jacobian as the Rust solvers. Built as the cdylib
//! example `work_precision_ffi`:
//! `cargo build --release --example work_precision_ffi` →
//! `target/release/examples/libwork_precision_ffi.so`.
//!
//! A scene is an owned handle (`wp_scene_new` … `wp_scene_free`); no global state.

#[path = "scenes.rs"]
mod scenes;

use chargedgas::ode::OdeSystem;
use scenes::{Scene, N};

/// Number of scenes; index `i` is `Scene::new(i)` (names and data in `scenes.csv`).
#[no_mangle]
pub extern "C" fn wp_scene_count() -> u32 {
    Scene::count() as u32
}

/// A new handle to scene `index`, or null for an unknown index. Free it with `wp_scene_free`.
/// Builds the scene's right-hand side once (a kinetic scene: ≈ 0.1 s); `wp_rhs`/`wp_jac` then
/// only evaluate it.
#[no_mangle]
pub extern "C" fn wp_scene_new(index: u32) -> *mut Scene {
    match Scene::new(index as usize) {
        Some(scene) => Box::into_raw(Box::new(scene)),
        None => std::ptr::null_mut(),
    }
}

/// Frees a handle from `wp_scene_new` (null is ignored).
///
/// # Safety
/// `scene` must come from `wp_scene_new` and not have been freed.
#[no_mangle]
pub unsafe extern "C" fn wp_scene_free(scene: *mut Scene) {
    if !scene.is_null() {
        // SAFETY: the pointer came from Box::into_raw in wp_scene_new (caller's contract).
        drop(unsafe { Box::from_raw(scene) });
    }
}

/// dy = f(t, y). Returns 0 on success, 1 if y is outside the scene's domain or f is non-finite
/// (dy is then NaN), 2 for a null handle.
///
/// # Safety
/// `scene` must be a live handle; `y` must point to N readable and `dy` to N writable f64.
#[no_mangle]
pub unsafe extern "C" fn wp_rhs(scene: *const Scene, t: f64, y: *const f64, dy: *mut f64) -> i32 {
    // SAFETY: the caller guarantees a live handle and N valid f64 behind each pointer.
    let Some(scene) = (unsafe { scene.as_ref() }) else {
        return 2;
    };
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

/// The N×N Jacobian (row-major) at (t, y), as the Rust integrator computes it (the trait's
/// finite-difference default unless the scene overrides it). Returns as `wp_rhs`.
///
/// # Safety
/// `scene` must be a live handle; `y` must point to N readable and `jac` to N·N writable f64.
#[no_mangle]
pub unsafe extern "C" fn wp_jac(scene: *const Scene, t: f64, y: *const f64, jac: *mut f64) -> i32 {
    // SAFETY: the caller guarantees a live handle and N (resp. N·N) valid f64 behind the pointers.
    let Some(scene) = (unsafe { scene.as_ref() }) else {
        return 2;
    };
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

/// The observed state of an integrated one (kinetic scenes: (n, T, ⟨δq²⟩) of
/// z = (ln n, ln T, ⟨δq²⟩); other scenes: a copy). Returns 0, or 2 for a null handle.
///
/// # Safety
/// `scene` must be a live handle; `y` must point to N readable and `obs` to N writable f64.
#[no_mangle]
pub unsafe extern "C" fn wp_observe(scene: *const Scene, y: *const f64, obs: *mut f64) -> i32 {
    // SAFETY: the caller guarantees a live handle and N valid f64 behind each pointer.
    let Some(scene) = (unsafe { scene.as_ref() }) else {
        return 2;
    };
    let (y, obs) = unsafe { (&*(y as *const [f64; N]), &mut *(obs as *mut [f64; N])) };
    *obs = scene.observe(y);
    0
}
