//! Copies that bypass the cache, for arrays written once and not read soon (a full map's
//! columns): an ordinary store to a line not in the cache first reads the line from memory,
//! so writing an array that way moves its bytes twice. On x86-64 the aligned body of a copy
//! goes by non-temporal stores, 32 bytes at a time with AVX and 16 bytes (SSE2, in every
//! x86-64 CPU) without; elsewhere, and for the unaligned ends, it is an ordinary copy.

/// Copies smaller than this go the ordinary way: their lines are few, and likely cached.
const STREAM_MIN_BYTES: usize = 1024;

/// Copies `src` into `dst` (of the same length). Call [`fence`] before anything else reads
/// `dst`, or before handing it to another thread.
pub fn stream_copy<T: bytemuck::Pod>(dst: &mut [T], src: &[T]) {
    assert_eq!(
        dst.len(),
        src.len(),
        "a streamed copy between unequal slices"
    );
    let (dst, src): (&mut [u8], &[u8]) = (bytemuck::cast_slice_mut(dst), bytemuck::cast_slice(src));
    #[cfg(target_arch = "x86_64")]
    if dst.len() >= STREAM_MIN_BYTES {
        // 32 bytes at a time where the CPU has AVX, else 16.
        let wide = std::arch::is_x86_feature_detected!("avx");
        let step = if wide { 32 } else { 16 };
        let head = dst.as_ptr().align_offset(step).min(dst.len());
        let body = (dst.len() - head) / step * step;
        let (dst_head, rest) = dst.split_at_mut(head);
        let (dst_body, dst_tail) = rest.split_at_mut(body);
        let (src_head, rest) = src.split_at(head);
        let (src_body, src_tail) = rest.split_at(body);
        dst_head.copy_from_slice(src_head);
        if wide {
            // SAFETY: the CPU has AVX, checked above; the body starts at a 32-byte boundary
            // (`align_offset`) and is whole 32-byte pieces.
            unsafe { stream_wide(dst_body, src_body) };
        } else {
            for (to, from) in dst_body.chunks_exact_mut(16).zip(src_body.chunks_exact(16)) {
                use std::arch::x86_64::{__m128i, _mm_loadu_si128, _mm_stream_si128};
                // SAFETY: `from` is 16 readable bytes (an unaligned load); `to` is 16
                // writable bytes at a 16-byte boundary (the body starts at one:
                // `align_offset`), as the aligned streaming store requires. SSE2 is part of
                // x86-64.
                unsafe {
                    let value = _mm_loadu_si128(from.as_ptr().cast::<__m128i>());
                    _mm_stream_si128(to.as_mut_ptr().cast::<__m128i>(), value);
                }
            }
        }
        dst_tail.copy_from_slice(src_tail);
        return;
    }
    dst.copy_from_slice(src);
}

/// The body of a streamed copy by 32-byte non-temporal stores: `dst` starts at a 32-byte
/// boundary and both are whole 32-byte pieces, of the same length.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn stream_wide(dst: &mut [u8], src: &[u8]) {
    use std::arch::x86_64::{__m256i, _mm256_loadu_si256, _mm256_stream_si256};
    for (to, from) in dst.chunks_exact_mut(32).zip(src.chunks_exact(32)) {
        // SAFETY: `from` is 32 readable bytes (an unaligned load); `to` is 32 writable bytes
        // at a 32-byte boundary (the caller's promise), as the aligned streaming store
        // requires; the CPU has AVX (the caller's promise).
        unsafe {
            let value = _mm256_loadu_si256(from.as_ptr().cast::<__m256i>());
            _mm256_stream_si256(to.as_mut_ptr().cast::<__m256i>(), value);
        }
    }
}

/// Orders this thread's streamed stores before its later stores (and so before whatever
/// hands the memory on), as the non-temporal stores require.
pub fn fence() {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SFENCE has no operands and no requirement beyond SSE, part of x86-64.
    unsafe {
        std::arch::x86_64::_mm_sfence()
    };
}

#[cfg(test)]
mod tests {
    use super::{fence, stream_copy};

    /// `len` values of `src` from `from` streamed to `dst` at `at`, and whether `dst` then
    /// holds exactly `expected` there (bit for bit) and its old values around it.
    fn copied_right<T: bytemuck::Pod + PartialEq>(
        src: &[T],
        from: usize,
        [at, len]: [usize; 2],
        fill: T,
        expected: &[T],
    ) -> bool {
        let mut dst = vec![fill; len + 40];
        stream_copy(&mut dst[at..at + len], &src[from..from + len]);
        fence();
        let bytes = |values: &[T]| bytemuck::cast_slice::<T, u8>(values).to_vec();
        bytes(&dst[at..at + len]) == bytes(expected)
            && dst[..at].iter().chain(&dst[at + len..]).all(|&v| v == fill)
    }

    #[test]
    fn streamed_copies_are_plain_copies() {
        let floats: Vec<f32> = (0..6000).map(|i| i as f32 * 0.37 - 900.0).collect();
        let bits: Vec<u16> = (0..6000u16).map(|i| i.wrapping_mul(7919)).collect();
        // Around the streaming threshold.
        for len in [0, 1, 255, 256, 257, 600, 1031, 4093] {
            // Every offset from a 32-byte boundary, for both element sizes.
            for at in 0..17 {
                assert!(
                    copied_right(&floats, 3, [at, len], -1.0, &floats[3..3 + len]),
                    "f32 {len} at {at}"
                );
                assert!(
                    copied_right(&bits, 5, [at, len], 1, &bits[5..5 + len]),
                    "u16 {len} at {at}"
                );
            }
        }
    }

    #[test]
    fn the_copy_check_can_fail() {
        let floats: Vec<f32> = (0..3000).map(|i| i as f32).collect();
        assert!(copied_right(&floats, 3, [5, 2000], -1.0, &floats[3..2003]));
        assert!(!copied_right(&floats, 4, [5, 2000], -1.0, &floats[3..2003]));
    }
}
