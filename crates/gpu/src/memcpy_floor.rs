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
