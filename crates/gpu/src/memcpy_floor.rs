//! `deltaspace bench`'s physical floor for a full map's host side: a plain copy of the full
//! map's host bytes, on every thread, from one warm buffer into another. What the host's
//! memory can move is the bound on any readback and decode of those bytes.

use rayon::prelude::*;

/// Bytes of one thread's piece of the copy: large enough for `memcpy`'s streaming path.
const PIECE: usize = 4 << 20;

/// Two warm buffers of the full map's host bytes.
pub struct MemcpyFloor {
    from: Vec<u8>,
    to: Vec<u8>,
}

impl MemcpyFloor {
    /// Buffers of `bytes` bytes, every page already touched (a floor measures copying, not
    /// page faults).
    pub fn new(bytes: usize) -> Self {
        let from: Vec<u8> = (0..bytes).map(|i| i as u8).collect();
        MemcpyFloor {
            to: vec![1; bytes],
            from,
        }
    }

    /// Bytes copied by one run.
    pub fn bytes(&self) -> u64 {
        self.from.len() as u64
    }

    /// Copies every byte once; returns the seconds it took.
    pub fn run(&mut self) -> f64 {
        let started = std::time::Instant::now();
        self.to
            .par_chunks_mut(PIECE)
            .zip(self.from.par_chunks(PIECE))
            .for_each(|(to, from)| to.copy_from_slice(from));
        let seconds = started.elapsed().as_secs_f64();
        std::hint::black_box(&self.to);
        seconds
    }
}

/// Bytes between the writes of [`first_touch`]: one a 4 KiB page.
const PAGE: usize = 4096;

/// Seconds to make `bytes` of fresh anonymous memory resident, on every thread: one write
/// a page, with the huge-page advice the map's arrays get (`MapArrays`), the way a map's
/// first writes meet its new arrays. The mapping is new and unmapped after, so the kernel
/// must find and zero every page (where the machine hands freed memory back to its host,
/// the host must supply it again). `None` where no mapping could be made (or off Linux).
pub fn first_touch(bytes: usize) -> Option<f64> {
    #[cfg(target_os = "linux")]
    {
        let bytes = bytes.max(PAGE);
        // SAFETY: a new private anonymous mapping, checked for failure; nothing else sees it.
        let ptr = unsafe {
            libc::mmap(
                std::ptr::null_mut(),
                bytes,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
                -1,
                0,
            )
        };
        if ptr == libc::MAP_FAILED {
            return None;
        }
        // SAFETY: the mapping was just made, `bytes` long; advice changes no contents.
        unsafe { libc::madvise(ptr, bytes, libc::MADV_HUGEPAGE) };
        let base = ptr as usize;
        let started = std::time::Instant::now();
        (0..bytes.div_ceil(PIECE))
            .into_par_iter()
            .for_each(|piece| {
                let end = ((piece + 1) * PIECE).min(bytes);
                for offset in (piece * PIECE..end).step_by(PAGE) {
                    // SAFETY: offset < bytes, inside the mapping; each page is written by the one
                    // thread that owns its piece.
                    unsafe { std::ptr::write_volatile((base + offset) as *mut u8, 1) };
                }
            });
        let seconds = started.elapsed().as_secs_f64();
        // SAFETY: the mapping made above, unmapped once, after every write has returned.
        unsafe { libc::munmap(ptr, bytes) };
        Some(seconds)
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = bytes;
        None
    }
}
