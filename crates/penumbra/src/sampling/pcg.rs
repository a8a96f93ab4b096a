/// PCG32 (O'Neill 2014, XSH-RR): small, fast and stable across versions, so images depend
/// only on the seed, never on a dependency's release.
#[derive(Clone, Debug)]
pub struct Pcg32 {
    state: u64,
    inc: u64,
}

const MULT: u64 = 6364136223846793005;

/// 32 random bits as a uniform number in [0, 1) (the top 24: never rounds up to 1).
#[inline(always)]
pub(super) fn to_unit(bits: u32) -> f32 {
    (bits >> 8) as f32 * (1.0 / 16_777_216.0)
}

impl Pcg32 {
    /// A generator on stream `stream` (any value) started from `seed`.
    #[inline]
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut rng = Pcg32 {
            state: 0,
            inc: (stream << 1) | 1,
        };
        rng.next_u32();
        rng.state = rng.state.wrapping_add(seed);
        rng.next_u32();
        rng
    }

    /// Next 32 uniformly distributed bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let (state, bits) = Self::step(self.state, self.inc);
        self.state = state;
        bits
    }

    /// One step of the generator on (`state`, `inc`): the next state and the output.
    #[inline(always)]
    pub(super) fn step(state: u64, inc: u64) -> (u64, u32) {
        let xorshifted = (((state >> 18) ^ state) >> 27) as u32;
        let rot = (state >> 59) as u32;
        (
            state.wrapping_mul(MULT).wrapping_add(inc),
            xorshifted.rotate_right(rot),
        )
    }

    /// The generator's state and increment.
    #[inline(always)]
    pub(super) fn parts(&self) -> (u64, u64) {
        (self.state, self.inc)
    }

    /// Sets the state (after steps taken with [`Pcg32::step`]).
    #[inline(always)]
    pub(super) fn set_state(&mut self, state: u64) {
        self.state = state;
    }

    /// Uniform in [0, 1), with 24 random bits so the result never rounds up to 1.
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        to_unit(self.next_u32())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_reference_sequence() {
        // First outputs of the reference pcg32 demo (seed 42, stream 54).
        let mut r = Pcg32::new(42, 54);
        let got: Vec<u32> = (0..6).map(|_| r.next_u32()).collect();
        assert_eq!(
            got,
            [0xa15c02b7, 0x7b47f409, 0xba1d3330, 0x83d2f293, 0xbfa4784b, 0xcbed606e]
        );
    }

    #[test]
    fn floats_are_in_unit_interval_with_sane_mean() {
        let mut r = Pcg32::new(1, 2);
        let n = 100_000;
        let mut sum = 0.0f64;
        for _ in 0..n {
            let x = r.next_f32();
            assert!((0.0..1.0).contains(&x));
            sum += x as f64;
        }
        assert!((sum / n as f64 - 0.5).abs() < 0.01);
    }
}
