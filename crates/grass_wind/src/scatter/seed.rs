//! The integer hash a field's blades are drawn from, the same in Rust and in WGSL
//! (`field_common.wgsl`'s `seed_hash`): `u32` multiplications, shifts and exclusive ors
//! are exact on both, so the CPU and the GPU draw the same numbers bit for bit.

/// A 32-bit integer hash with good avalanche (the "lowbias32" mixer: two multiply,
/// xor-shift rounds).
pub const fn hash(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7FEB_352D);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846C_A68B);
    x ^= x >> 16;
    x
}

/// The key of a field's seed: both halves of the 64-bit seed mixed into 32 bits.
pub const fn field_key(seed: u64) -> u32 {
    hash((seed as u32) ^ hash((seed >> 32) as u32 ^ 0x5851_F42D))
}

/// The key of the chunk at `cell` of the field whose key is `field`.
pub const fn chunk_key(field: u32, cell: (u32, u32)) -> u32 {
    hash(cell.1 ^ hash(cell.0 ^ hash(field)))
}

/// The seed of the chunk whose key is `chunk`: its blades' keys are one hash of it
/// each ([`blade_key`]), so the GPU keeps it beside the chunk's slot.
pub const fn chunk_seed(chunk: u32) -> u32 {
    hash(chunk ^ 0x68E3_1DA4)
}

/// The key of blade `index` of the chunk whose key is `chunk`.
pub const fn blade_key(chunk: u32, index: u32) -> u32 {
    hash(index ^ chunk_seed(chunk))
}

/// Draw `channel` of the blade whose key is `blade`.
pub const fn draw(blade: u32, channel: u32) -> u32 {
    hash(blade.wrapping_add(channel.wrapping_mul(0x9E37_79B9)))
}

/// A draw as a number in [0, 1): its top 24 bits over 2²⁴, exact in `f32`.
pub fn unit(bits: u32) -> f32 {
    (bits >> 8) as f32 * (1.0 / 16_777_216.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hash_mixes_every_bit_and_spreads_draws_evenly() {
        // Every step keeps 0 at 0; one bit in changes about half the bits out.
        assert_eq!(hash(0), 0);
        let mut flipped = 0u32;
        for x in 0..1000u32 {
            for bit in 0..32 {
                flipped += (hash(x) ^ hash(x ^ (1 << bit))).count_ones();
            }
        }
        let mean = f64::from(flipped) / (1000.0 * 32.0);
        assert!((15.5..16.5).contains(&mean), "{mean} bits flip");
        // Units are in [0, 1) and even: ten bins each hold about a tenth.
        let mut bins = [0u32; 10];
        for i in 0..100_000u32 {
            let u = unit(draw(blade_key(chunk_key(field_key(7), (3, 4)), i), 2));
            assert!((0.0..1.0).contains(&u));
            bins[(u * 10.0) as usize] += 1;
        }
        assert!(
            bins.iter().all(|&b| (9_500..10_500).contains(&b)),
            "{bins:?}"
        );
        assert_eq!(unit(u32::MAX), 1.0 - 1.0 / 16_777_216.0);
        // Seeds differing only in their high half give different keys.
        assert_ne!(field_key(1), field_key(1 | 1 << 32));
        assert_ne!(chunk_key(9, (1, 2)), chunk_key(9, (2, 1)));
    }
}
