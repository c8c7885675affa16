//! A deterministic pseudo-random source (SplitMix64), so test states are reproducible.

pub struct Sample(u64);

impl Sample {
    pub fn new(seed: u64) -> Sample {
        Sample(seed)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    pub fn vec3(&mut self, scale: f64) -> [f64; 3] {
        [
            self.range(-scale, scale),
            self.range(-scale, scale),
            self.range(-scale, scale),
        ]
    }

    /// A nondimensional CR3BP state near L1 (x within 0.01 of 0.8369, |z| < 0.05, speeds up to
    /// 0.1): where the coupled checks place their reference point.
    pub fn near_l1(&mut self) -> [f64; 6] {
        [
            0.8369 + self.range(-0.01, 0.01),
            self.range(-0.01, 0.01),
            self.range(-0.05, 0.05),
            self.range(-0.01, 0.01),
            self.range(-0.1, 0.1),
            self.range(-0.01, 0.01),
        ]
    }

    /// Unit Euler parameters of a random rotation of moderate size.
    pub fn euler_parameters(&mut self) -> [f64; 4] {
        let v = self.vec3(0.6);
        let n = (1.0 + v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / n, v[1] / n, v[2] / n, 1.0 / n]
    }
}
