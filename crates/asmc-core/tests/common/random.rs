//! A small seeded generator for random test problems (the same numbers on
//! every run and machine).

use nalgebra::{SMatrix, SVector};

/// splitmix64 with Box–Muller normals.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform integer in [lo, hi].
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }

    pub fn bool(&mut self) -> bool {
        self.next_u64() & 1 == 1
    }

    /// Standard normal.
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    pub fn matrix<const R: usize, const C: usize>(&mut self) -> SMatrix<f64, R, C> {
        SMatrix::from_fn(|_, _| self.normal())
    }

    pub fn vector<const R: usize>(&mut self) -> SVector<f64, R> {
        SVector::from_fn(|_, _| self.normal())
    }

    /// An `R × C` matrix of rank at most `rank` (a product of random factors).
    pub fn matrix_of_rank<const R: usize, const C: usize>(
        &mut self,
        rank: usize,
    ) -> SMatrix<f64, R, C> {
        let mut m = SMatrix::<f64, R, C>::zeros();
        for _ in 0..rank {
            let u = self.vector::<R>();
            let v = self.vector::<C>();
            m += u * v.transpose();
        }
        m
    }
}
