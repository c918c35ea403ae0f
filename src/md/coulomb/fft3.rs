//! Three-dimensional real-to-complex FFT of a periodic M³ mesh (realfft along z, rustfft along
//! y and x), parallel over independent lines on the caller's pool. Every line is transformed by
//! the same plan whatever thread runs it, so results do not depend on the thread count.
//!
//! Layouts (M mesh points per side, H = M/2 + 1 kept wavenumbers along z):
//! - real mesh: `r[(x·M + y)·M + z]`;
//! - spectrum, as seen by the kernel of [`RealFft3::convolve`]: `t[(ky·H + kz)·M + kx]`;
//!   unnormalised, forward e^{−2πi k·j/M}.
//!
//! The x pass, the kernel and the inverse x pass run per ky block in one task, which gathers
//! its rows from the (x, y, kz) planes into a cache-resident block and writes them back.

use rayon::prelude::*;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// Plans and the intermediate buffer of one mesh size.
pub struct RealFft3 {
    m: usize,
    h: usize,
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
    /// The spectrum in the (x, y, kz) layout between the z pass and the x pass.
    planes: Vec<Complex<f64>>,
}

impl std::fmt::Debug for RealFft3 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RealFft3").field("m", &self.m).finish()
    }
}

impl Clone for RealFft3 {
    fn clone(&self) -> Self {
        Self::new(self.m)
    }
}

impl RealFft3 {
    pub fn new(m: usize) -> Self {
        let mut real = RealFftPlanner::<f64>::new();
        let mut complex = FftPlanner::<f64>::new();
        let h = m / 2 + 1;
        Self {
            m,
            h,
            r2c: real.plan_fft_forward(m),
            c2r: real.plan_fft_inverse(m),
            forward: complex.plan_fft_forward(m),
            inverse: complex.plan_fft_inverse(m),
            planes: vec![Complex::new(0.0, 0.0); m * m * h],
        }
    }

    /// Length of the spectrum buffer, M·M·(M/2 + 1).
    pub fn spectrum_len(&self) -> usize {
        self.m * self.m * self.h
    }

    /// Convolution on the periodic mesh: `real` ← IFFT(kernel · FFT(real)) (unnormalised
    /// transforms), returning Σ_k kernel(k)·|FFT(real)(k)|² over the *whole* spectrum (each
    /// stored kz stands for ±kz: weight 2, except kz = 0 and the Nyquist plane). `kernel` has
    /// [`RealFft3::spectrum_len`] values in the layout (ky, kz, kx) of the module docs.
    pub fn convolve(&mut self, real: &mut [f64], kernel: &[f64], pool: &rayon::ThreadPool) -> f64 {
        let (m, h) = (self.m, self.h);
        assert_eq!(real.len(), m * m * m, "RealFft3: real mesh of M³ values");
        assert_eq!(
            kernel.len(),
            m * m * h,
            "RealFft3: kernel of M²(M/2+1) values"
        );
        let (r2c, c2r) = (&self.r2c, &self.c2r);
        let (fwd, inv) = (&self.forward, &self.inverse);
        let planes = &mut self.planes;
        let plane_scratch = || {
            let real_len = r2c.get_scratch_len().max(c2r.get_scratch_len());
            let fft_len = fwd
                .get_inplace_scratch_len()
                .max(inv.get_inplace_scratch_len());
            PlaneScratch::new(m, h, real_len, fft_len)
        };
        pool.install(|| {
            // z (real → complex), then y, one x plane per task.
            real.par_chunks_mut(m * m)
                .zip(planes.par_chunks_mut(m * h))
                .for_each_init(plane_scratch, |s, (r_plane, c_plane)| {
                    for (r_row, c_row) in r_plane.chunks_mut(m).zip(c_plane.chunks_mut(h)) {
                        r2c.process_with_scratch(r_row, c_row, &mut s.real_scratch)
                            .expect("realfft: lengths fixed at construction");
                    }
                    s.along_y(c_plane, fwd.as_ref(), m, h);
                });
            // Along x, the kernel, and back along x: one ky block per task. The block gathers
            // the rows (x, ky, ·) of every plane; no two tasks touch the same row.
            let shared = SharedRows(planes.as_mut_ptr());
            let energy: Vec<f64> = (0..m)
                .into_par_iter()
                .map_init(
                    || {
                        let len = fwd
                            .get_inplace_scratch_len()
                            .max(inv.get_inplace_scratch_len());
                        (
                            vec![Complex::new(0.0, 0.0); m * h],
                            vec![Complex::new(0.0, 0.0); len],
                        )
                    },
                    |(block, scratch), ky| {
                        let shared = &shared;
                        for x in 0..m {
                            // SAFETY: row (x, ky) lies inside `planes` and only task ky uses it.
                            let row = unsafe { shared.row(x * m + ky, h) };
                            for (kz, v) in row.iter().enumerate() {
                                block[kz * m + x] = *v;
                            }
                        }
                        fwd.process_with_scratch(block, scratch);
                        let g = &kernel[ky * h * m..][..h * m];
                        let mut e = 0.0;
                        for (kz, (line, g)) in block.chunks_mut(m).zip(g.chunks(m)).enumerate() {
                            let w = if kz == 0 || (m % 2 == 0 && kz == h - 1) {
                                1.0
                            } else {
                                2.0
                            };
                            for (v, g) in line.iter_mut().zip(g) {
                                e += w * g * v.norm_sqr();
                                *v *= *g;
                            }
                        }
                        inv.process_with_scratch(block, scratch);
                        for x in 0..m {
                            // SAFETY: as above.
                            let row = unsafe { shared.row(x * m + ky, h) };
                            for (kz, v) in row.iter_mut().enumerate() {
                                *v = block[kz * m + x];
                            }
                        }
                        e
                    },
                )
                .collect();
            // Back along y, then z (complex → real).
            real.par_chunks_mut(m * m)
                .zip(planes.par_chunks_mut(m * h))
                .for_each_init(plane_scratch, |s, (r_plane, c_plane)| {
                    s.along_y(c_plane, inv.as_ref(), m, h);
                    for (c_row, r_row) in c_plane.chunks_mut(h).zip(r_plane.chunks_mut(m)) {
                        // The kz = 0 and Nyquist terms of a real mesh are real; round-off of
                        // the x and y passes is dropped here.
                        c_row[0].im = 0.0;
                        if m % 2 == 0 {
                            c_row[h - 1].im = 0.0;
                        }
                        c2r.process_with_scratch(c_row, r_row, &mut s.real_scratch)
                            .expect("realfft: lengths fixed at construction");
                    }
                });
            energy.iter().sum()
        })
    }
}

/// The (x, y, kz) buffer shared by the x-pass tasks, each of which owns distinct rows.
struct SharedRows(*mut Complex<f64>);

// SAFETY: tasks only reach rows through `row`, and the callers guarantee disjoint rows.
unsafe impl Sync for SharedRows {}

impl SharedRows {
    /// Row `r` (of length `h`).
    ///
    /// # Safety
    /// `r·h + h` must not exceed the buffer, and no other live reference may cover row `r`.
    #[allow(clippy::mut_from_ref)]
    unsafe fn row(&self, r: usize, h: usize) -> &mut [Complex<f64>] {
        std::slice::from_raw_parts_mut(self.0.add(r * h), h)
    }
}

/// Per-task buffers of the plane passes.
struct PlaneScratch {
    real_scratch: Vec<Complex<f64>>,
    transposed: Vec<Complex<f64>>,
    fft_scratch: Vec<Complex<f64>>,
}

impl PlaneScratch {
    fn new(m: usize, h: usize, real_len: usize, fft_len: usize) -> Self {
        let zero = Complex::new(0.0, 0.0);
        Self {
            real_scratch: vec![zero; real_len],
            transposed: vec![zero; m * h],
            fft_scratch: vec![zero; fft_len],
        }
    }

    /// Transforms one (y, kz) plane along y: transpose, batch FFT of the H lines, transpose back.
    fn along_y(&mut self, plane: &mut [Complex<f64>], fft: &dyn Fft<f64>, m: usize, h: usize) {
        for y in 0..m {
            for kz in 0..h {
                self.transposed[kz * m + y] = plane[y * h + kz];
            }
        }
        fft.process_with_scratch(&mut self.transposed, &mut self.fft_scratch);
        for y in 0..m {
            for kz in 0..h {
                plane[y * h + kz] = self.transposed[kz * m + y];
            }
        }
    }
}
