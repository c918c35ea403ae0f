//! Three-dimensional real-to-complex FFT of a periodic M³ mesh (realfft along z, rustfft along
//! y and x), parallel over independent lines on the caller's pool. Every line is transformed by
//! the same plan whatever thread runs it, so results do not depend on the thread count.
//!
//! Layouts (M mesh points per side, H = M/2 + 1 kept wavenumbers along z):
//! - real mesh: `r[(x·M + y)·M + z]`;
//! - spectrum: `t[(ky·H + kz)·M + kx]` (x innermost, so the last forward pass and the first
//!   inverse pass run on contiguous lines); unnormalised, forward e^{−2πi k·j/M}.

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

    /// Forward transform of `real` (M³ values, overwritten as scratch) into `spectrum`.
    pub fn forward(
        &mut self,
        real: &mut [f64],
        spectrum: &mut [Complex<f64>],
        pool: &rayon::ThreadPool,
    ) {
        let (m, h) = (self.m, self.h);
        assert_eq!(real.len(), m * m * m, "RealFft3: real mesh of M³ values");
        assert_eq!(
            spectrum.len(),
            m * m * h,
            "RealFft3: spectrum of M²(M/2+1) values"
        );
        let (r2c, fwd) = (&self.r2c, &self.forward);
        let planes = &mut self.planes;
        pool.install(|| {
            // z (real → complex), then y, one x plane per task.
            real.par_chunks_mut(m * m)
                .zip(planes.par_chunks_mut(m * h))
                .for_each_init(
                    || {
                        PlaneScratch::new(
                            m,
                            h,
                            r2c.get_scratch_len(),
                            fwd.get_inplace_scratch_len(),
                        )
                    },
                    |s, (r_plane, c_plane)| {
                        for (r_row, c_row) in r_plane.chunks_mut(m).zip(c_plane.chunks_mut(h)) {
                            r2c.process_with_scratch(r_row, c_row, &mut s.real_scratch)
                                .expect("realfft: lengths fixed at construction");
                        }
                        s.along_y(c_plane, fwd.as_ref(), m, h);
                    },
                );
            // x, one ky block per task (gathered into the x-innermost layout).
            let planes = &*planes;
            spectrum.par_chunks_mut(h * m).enumerate().for_each_init(
                || vec![Complex::new(0.0, 0.0); fwd.get_inplace_scratch_len()],
                |scratch, (ky, block)| {
                    for kz in 0..h {
                        let line = &mut block[kz * m..(kz + 1) * m];
                        for (x, v) in line.iter_mut().enumerate() {
                            *v = planes[(x * m + ky) * h + kz];
                        }
                    }
                    fwd.process_with_scratch(block, scratch);
                },
            );
        });
    }

    /// Inverse (unnormalised) transform of `spectrum` (overwritten) into `real`.
    pub fn inverse(
        &mut self,
        spectrum: &mut [Complex<f64>],
        real: &mut [f64],
        pool: &rayon::ThreadPool,
    ) {
        let (m, h) = (self.m, self.h);
        assert_eq!(real.len(), m * m * m, "RealFft3: real mesh of M³ values");
        assert_eq!(
            spectrum.len(),
            m * m * h,
            "RealFft3: spectrum of M²(M/2+1) values"
        );
        let (c2r, inv) = (&self.c2r, &self.inverse);
        let planes = &mut self.planes;
        pool.install(|| {
            spectrum.par_chunks_mut(h * m).for_each_init(
                || vec![Complex::new(0.0, 0.0); inv.get_inplace_scratch_len()],
                |scratch, block| inv.process_with_scratch(block, scratch),
            );
            let spectrum = &*spectrum;
            real.par_chunks_mut(m * m)
                .zip(planes.par_chunks_mut(m * h))
                .enumerate()
                .for_each_init(
                    || {
                        PlaneScratch::new(
                            m,
                            h,
                            c2r.get_scratch_len(),
                            inv.get_inplace_scratch_len(),
                        )
                    },
                    |s, (x, (r_plane, c_plane))| {
                        for ky in 0..m {
                            for kz in 0..h {
                                c_plane[ky * h + kz] = spectrum[(ky * h + kz) * m + x];
                            }
                        }
                        s.along_y(c_plane, inv.as_ref(), m, h);
                        for (c_row, r_row) in c_plane.chunks_mut(h).zip(r_plane.chunks_mut(m)) {
                            // The kz = 0 and Nyquist terms of a real mesh are real; round-off
                            // of the x and y passes is dropped here.
                            c_row[0].im = 0.0;
                            if m % 2 == 0 {
                                c_row[h - 1].im = 0.0;
                            }
                            c2r.process_with_scratch(c_row, r_row, &mut s.real_scratch)
                                .expect("realfft: lengths fixed at construction");
                        }
                    },
                );
        });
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
