//! Functions of root length density (RLV) tabulated on DSSAT's RLV grid.
//!
//! DSSAT rounds RLV down to 0.001 cm/cm3 and keeps it within 0..4 cm/cm3 (MZ_ROOTGR, see
//! [`crate::roots`]), so after the first day of root growth every layer's RLV is one of 4001
//! values `k / 1000`. The logarithm of root water uptake (ROOTWU) and the root factor of N
//! uptake (MZ_NUPTAK `RFAC = 1 - exp(-8 RLV)`) are looked up for those values and computed for
//! any other RLV (e.g. the emergence RLV, which is not rounded). A table entry is the very
//! expression evaluated on `k as f64 / 1000.0`, which is the grid value bit for bit, so the
//! lookup changes no result; it only saves the `ln`/`exp` calls.

use crate::roots::MAX_RLV_CM_CM3;
use std::sync::OnceLock;

/// Grid steps per cm/cm3 (DSSAT's 0.001 rounding).
const STEPS_PER_UNIT: f64 = 1000.0;
/// Number of grid values, 0..=4 cm/cm3.
const GRID_LEN: usize = (MAX_RLV_CM_CM3 * STEPS_PER_UNIT) as usize + 1;

/// `ln(RLV)` and `1 - exp(-8 RLV)` per grid value.
struct RlvTable {
    ln: [f64; GRID_LEN],
    n_root_factor: [f64; GRID_LEN],
}

fn table() -> &'static RlvTable {
    static TABLE: OnceLock<Box<RlvTable>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = Box::new(RlvTable {
            ln: [0.0; GRID_LEN],
            n_root_factor: [0.0; GRID_LEN],
        });
        for k in 0..GRID_LEN {
            let rlv = k as f64 / STEPS_PER_UNIT;
            t.ln[k] = rlv.ln();
            t.n_root_factor[k] = n_root_factor_direct(rlv);
        }
        t
    })
}

/// The grid index of `rlv` when it is exactly a grid value.
#[inline]
fn grid_index(rlv: f64) -> Option<usize> {
    // The nearest step: adding 1.5 * 2^52 rounds |x| < 2^51 to an integer, held in the low
    // bits of the sum (a larger, negative or NaN rlv gives an index out of range or fails the
    // exact check below, which alone decides).
    const SHIFT: f64 = 6755399441055744.0;
    let shifted = rlv * STEPS_PER_UNIT + SHIFT;
    let k = (shifted.to_bits() as i64).wrapping_sub(SHIFT.to_bits() as i64) as usize;
    (k < GRID_LEN && (shifted - SHIFT) / STEPS_PER_UNIT == rlv).then_some(k)
}

/// `ln(rlv)`, from the table on the grid.
#[inline]
pub fn ln_rlv(rlv: f64) -> f64 {
    match grid_index(rlv) {
        Some(k) => table().ln[k],
        None => rlv.ln(),
    }
}

/// Root factor of N uptake, `1 - exp(-8 RLV)` (MZ_NUPTAK RFAC), from the table on the grid.
#[inline]
pub fn n_root_factor(rlv: f64) -> f64 {
    match grid_index(rlv) {
        Some(k) => table().n_root_factor[k],
        None => n_root_factor_direct(rlv),
    }
}

fn n_root_factor_direct(rlv: f64) -> f64 {
    1.0 - (-8.0 * rlv).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookups_equal_the_direct_functions_bit_for_bit() {
        let mut values: Vec<f64> = (0..GRID_LEN).map(|k| k as f64 / 1000.0).collect();
        // What MZ_ROOTGR's rounding produces, and values off the grid.
        let mut x = 0.000_37;
        while x < 4.2 {
            values.push((x * 1000.0_f64).trunc() / 1000.0);
            values.push(x);
            x *= 1.013;
        }
        values.extend([
            0.2 * 7.5 / 5.0,
            1e-5,
            4.0,
            4.0000001,
            1e300,
            -0.0,
            -0.001,
            -3.0,
        ]);
        for rlv in values {
            let rlv = std::hint::black_box(rlv);
            assert_eq!(ln_rlv(rlv).to_bits(), rlv.ln().to_bits(), "ln {rlv}");
            let direct = 1.0 - (-8.0 * rlv).exp();
            assert_eq!(n_root_factor(rlv).to_bits(), direct.to_bits(), "rfac {rlv}");
        }
        assert!(grid_index(0.123).is_some() && grid_index(0.1234).is_none());
    }
}
