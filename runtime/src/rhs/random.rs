//! Random numbers: one Mersenne Twister (MT19937) per agent, seeded by `srand`, shared by
//! `rand-int`, `rand-float` and indifferent selection, so a seeded run repeats exactly.

use tern_compiler::symbols::{Number, Symbol};
use tern_compiler::{Arity, FunctionUse};

use super::{Outcome, RhsCall, RhsFunctions};

/// MT19937, the generator Soar uses, so seeds mean what they mean in Soar.
#[derive(Debug, Clone)]
pub struct SoarRandom {
    state: Box<[u32; 624]>,
    index: usize,
}

impl Default for SoarRandom {
    fn default() -> Self {
        SoarRandom::seeded(5489)
    }
}

impl SoarRandom {
    pub fn seeded(seed: u32) -> SoarRandom {
        let mut state = Box::new([0u32; 624]);
        state[0] = seed;
        for i in 1..624 {
            let previous = state[i - 1];
            state[i] =
                1_812_433_253u32.wrapping_mul(previous ^ (previous >> 30)).wrapping_add(i as u32);
        }
        SoarRandom { state, index: 624 }
    }

    /// The next raw 32-bit draw.
    pub fn next_u32(&mut self) -> u32 {
        if self.index >= 624 {
            self.twist();
        }
        let mut y = self.state[self.index];
        self.index += 1;
        y ^= y >> 11;
        y ^= (y << 7) & 0x9d2c_5680;
        y ^= (y << 15) & 0xefc6_0000;
        y ^ (y >> 18)
    }

    fn twist(&mut self) {
        for i in 0..624 {
            let y = (self.state[i] & 0x8000_0000) | (self.state[(i + 1) % 624] & 0x7fff_ffff);
            let mut next = self.state[(i + 397) % 624] ^ (y >> 1);
            if y & 1 != 0 {
                next ^= 0x9908_b0df;
            }
            self.state[i] = next;
        }
        self.index = 0;
    }

    /// A float in [0, 1], both ends included, as Soar's `SoarRand()`.
    pub fn next_f64(&mut self) -> f64 {
        f64::from(self.next_u32()) * (1.0 / 4_294_967_295.0)
    }

    /// An integer in [0, n], as Soar's `SoarRandInt(n)`: mask and reject.
    pub fn next_up_to(&mut self, n: u32) -> u32 {
        let mut used = n;
        used |= used >> 1;
        used |= used >> 2;
        used |= used >> 4;
        used |= used >> 8;
        used |= used >> 16;
        loop {
            let value = self.next_u32() & used;
            if value <= n {
                return value;
            }
        }
    }
}

pub(super) fn register(functions: &mut RhsFunctions) {
    functions.register_builtin("rand-int", Arity::at_least(0), FunctionUse::VALUE, rand_int);
    functions.register_builtin("rand-float", Arity::at_least(0), FunctionUse::VALUE, rand_float);
}

/// The optional bound of `rand-int`/`rand-float`; arguments after the first are ignored, as
/// in Soar.
fn bound(call: &RhsCall<'_>, args: &[Symbol], name: &str) -> Result<Option<Number>, String> {
    let Some(&arg) = args.first() else {
        return Ok(None);
    };
    match call.symbols.number(arg) {
        Some(number) => Ok(Some(number)),
        None => Err(format!("Error: non-number ({}) passed to - {name}", call.display(arg))),
    }
}

/// `(rand-int [n])`: an integer in [0, n] for a positive n (a float n is truncated, and n is
/// taken modulo 2^32 as Soar's `uint32_t` cast takes it), otherwise a raw draw in
/// [0, 2^32 - 1].
fn rand_int(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let n = match bound(call, args, "rand-int")? {
        Some(Number::Int(n)) => n,
        Some(Number::Float(n)) => n as i64,
        None => 0,
    };
    let value = if n > 0 {
        call.effects.random.next_up_to(n as u32)
    } else {
        call.effects.random.next_u32()
    };
    Ok(Some(call.symbols.constants.transient().integer(i64::from(value))))
}

/// `(rand-float [n])`: a float in [0, n] for a positive n, otherwise in [0, 1]; both ends
/// can be drawn.
fn rand_float(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let n = bound(call, args, "rand-float")?.map_or(0.0, Number::as_f64);
    let draw = call.effects.random.next_f64();
    let value = if n > 0.0 { draw * n } else { draw };
    Ok(Some(call.symbols.constants.transient().float(value)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_reference_mt19937_stream() {
        let mut random = SoarRandom::seeded(1);
        let draws: Vec<u32> = (0..5).map(|_| random.next_u32()).collect();
        assert_eq!(
            draws,
            vec![1_791_095_845, 4_282_876_139, 3_093_770_124, 4_005_303_368, 491_263]
        );
    }
}
