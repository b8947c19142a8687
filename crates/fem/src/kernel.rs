//! Element geometry in blocks of [`LANES`] elements (structure of arrays inside a block) and the
//! fused tile kernel of the bulk internal force, vectorised across elements.
//!
//! The vector paths (AVX-512F with eight elements per register, AVX2 with four, or, on an
//! x86-64 CPU without AVX2, SSE2 with two; chosen at run time by `is_x86_feature_detected!`,
//! never FMA) evaluate one element per lane with
//! exactly the multiplications and additions of the scalar [`element::strain`],
//! [`element::stress`] and [`element::force`] in the same order; the nodal sums are then
//! accumulated element by element in ascending order.
//! All paths therefore give bit-identical forces.
//!
//! A tile's elements come in [`TileRun`]s; on the AVX2 path the runs whose elements have every
//! node in the tile (the tile's interior, most of its elements) skip the per-node tile test,
//! the group's bounds fold and the call per group of four (the loop over the run's groups is
//! one function); only the runs at the tile's edges take the checked path. Same operations,
//! same order, same bits.

use crate::element;

/// Elements per geometry block (one per AVX-512 lane).
pub(crate) const LANES: usize = 8;

/// Prefetch distance of the SIMD kernels in the geometry stream (bytes; the connectivity
/// stream, 12 B instead of 56 B per element, is prefetched 12/56 of it ahead, so both streams
/// are fetched for the same elements).
const PREFETCH_BYTES: usize = 3584;

/// Displacement prefetch distance beyond the highest node of a group of elements (nodes):
/// with a banded numbering the nodes a group touches for the first time lie just above the
/// nodes of the groups before it, in a stream that the hardware prefetcher alone serves late
/// (this prefetch saves 0.4–0.6 ms of a 1-thread 1 M-element update, ≈ 8.3 ms). It only
/// hints: on any other numbering it fetches a useless line, never a wrong result.
const PREFETCH_NODES: usize = 32;

/// The forces of the tile that follows this one in memory are prefetched while the elements
/// of the last 1/`NEXT_TILE_PART` of this tile's nodes are evaluated (`NEXT_TILE_PART` lines
/// per group). The caller zero-fills each tile's forces just before running its kernel, and
/// the tiles are consecutive chunks of one force array taken in ascending order (by the same
/// thread, except where rayon splits the range): without this prefetch that fill stalls on
/// write-allocate misses with nothing else to overlap (≈ 0.8 ms of a 1-thread 1 M-element
/// update); with it the lines are already cached. A hint only: on another layout it fetches
/// useless lines, never a wrong result.
const NEXT_TILE_PART: usize = 8;

/// A run of consecutive elements `[start, end)` of one node tile, in ascending order, and whether
/// every node of each of its elements lies in the tile (`interior`: the kernel then skips the
/// per-node tile test).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct TileRun {
    /// First element.
    pub(crate) start: u32,
    /// One past the last element.
    pub(crate) end: u32,
    /// Every node of every element of the run lies in the tile.
    pub(crate) interior: bool,
}

/// Appends the elements `els` (ascending) incident to the tile of nodes `nodes` to `runs` as
/// maximal runs of consecutive elements with the same [`TileRun::interior`] flag, computed from
/// the connectivity `conn`. The runs already in `runs` (earlier tiles') are never extended.
pub(crate) fn append_tile_runs(
    runs: &mut Vec<TileRun>,
    els: &[u32],
    conn: &[[u32; 3]],
    nodes: std::ops::Range<usize>,
) {
    let first = runs.len();
    for &e in els {
        let interior = conn[e as usize]
            .iter()
            .all(|&n| nodes.contains(&(n as usize)));
        let n = runs.len();
        match runs.last_mut() {
            Some(r) if first < n && r.end == e && r.interior == interior => r.end = e + 1,
            _ => runs.push(TileRun {
                start: e,
                end: e + 1,
                interior,
            }),
        }
    }
}

/// Gradients and area × thickness of [`LANES`] consecutive elements, lane `j` = element
/// `LANES·block + j`; 448 bytes, 64-byte aligned so each row is one aligned vector load.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub(crate) struct GeoBlock {
    /// `g[k][j]`: gradient component k (b1, b2, b3, c1, c2, c3) of lane j (1/m).
    g: [[f64; LANES]; 6],
    /// Area × thickness of lane j (m³).
    at: [f64; LANES],
}

/// Per-element gradients and area × thickness, stored in [`GeoBlock`]s (padding lanes zero).
#[derive(Clone, Debug, Default)]
pub(crate) struct Geometry {
    blocks: Vec<GeoBlock>,
    len: usize,
}

impl Geometry {
    /// Empty geometry with room for `n` elements.
    pub(crate) fn with_capacity(n: usize) -> Self {
        Geometry {
            blocks: Vec::with_capacity(n.div_ceil(LANES)),
            len: 0,
        }
    }

    /// Appends one element.
    pub(crate) fn push(&mut self, g: [f64; 6], at: f64) {
        let j = self.len % LANES;
        if j == 0 {
            self.blocks.push(GeoBlock::default());
        }
        let b = self.blocks.last_mut().expect("a block was just pushed");
        for (row, gk) in b.g.iter_mut().zip(g) {
            row[j] = gk;
        }
        b.at[j] = at;
        self.len += 1;
    }

    /// Gradients `[b1, b2, b3, c1, c2, c3]` of element `e`.
    #[inline(always)]
    pub(crate) fn grad(&self, e: usize) -> [f64; 6] {
        let b = &self.blocks[e / LANES];
        let j = e % LANES;
        [
            b.g[0][j], b.g[1][j], b.g[2][j], b.g[3][j], b.g[4][j], b.g[5][j],
        ]
    }

    /// Area × thickness of element `e`.
    #[inline(always)]
    pub(crate) fn at(&self, e: usize) -> f64 {
        self.blocks[e / LANES].at[e % LANES]
    }
}

/// Instruction sets of the tile kernel, in increasing order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Simd {
    /// One element at a time (on x86-64 only the tests ask for it).
    #[cfg_attr(target_arch = "x86_64", allow(dead_code))]
    Scalar,
    /// Two elements in SSE2 lanes (x86-64 baseline).
    Sse2,
    /// Four elements in AVX2 lanes.
    Avx2,
    /// Eight elements in AVX-512 lanes (AVX2 for groups of four).
    Avx512,
}

impl Simd {
    /// The widest set this CPU supports.
    pub(crate) fn detect() -> Simd {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                if std::arch::is_x86_feature_detected!("avx512f") {
                    return Simd::Avx512;
                }
                return Simd::Avx2;
            }
            Simd::Sse2
        }
        #[cfg(not(target_arch = "x86_64"))]
        Simd::Scalar
    }
}

/// Inputs of the element kernels: the fused tile kernel and the scalar per-element stress and
/// force that every other bulk loop (two-pass kernel, stresses, stiffness product) calls.
pub(crate) struct TileKernel<'a> {
    /// Elastic constants (D11, D12, D33).
    pub(crate) d: (f64, f64, f64),
    /// Nodal displacements.
    pub(crate) u: &'a [[f64; 2]],
    /// Connectivity.
    pub(crate) conn: &'a [[u32; 3]],
    /// Element geometry.
    pub(crate) geo: &'a Geometry,
    /// Initial stress per element, if any.
    pub(crate) s0: Option<&'a [[f64; 3]]>,
}

impl TileKernel<'_> {
    /// Adds the forces of the elements of `runs` (ascending) to the tile `ft` of nodes starting
    /// at `n0` (nodes outside the tile are skipped), in ascending element order, with the
    /// instruction set `simd` (lowered to what the CPU has).
    ///
    /// # Safety
    /// Every node of every element of a run flagged [`TileRun::interior`] must lie in
    /// `n0..n0 + ft.len()` (as [`append_tile_runs`] sets the flag from this kernel's
    /// connectivity); the AVX2 path then writes the tile without testing.
    pub(crate) unsafe fn run_tile(
        &self,
        runs: &[TileRun],
        n0: u32,
        ft: &mut [[f64; 2]],
        simd: Simd,
    ) {
        assert!(
            n0 as usize + ft.len() <= self.u.len(),
            "tile beyond the displacements"
        );
        match simd.min(Simd::detect()) {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU has AVX2 and AVX-512F (run-time detection).
            Simd::Avx512 => unsafe { self.run_tile_avx512(runs, n0, ft) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU has AVX2 (run-time detection).
            Simd::Avx2 => unsafe { self.run_tile_avx2(runs, n0, ft) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: SSE2 is part of the x86-64 baseline.
            Simd::Sse2 => unsafe { self.run_tile_sse2(runs, n0, ft) },
            _ => {
                for r in runs {
                    for e in r.start as usize..r.end as usize {
                        self.one(e, n0, ft);
                    }
                }
            }
        }
    }

    /// Stress (σ₀ included) of element `e`: [`element::strain`] then [`element::stress`].
    #[inline(always)]
    pub(crate) fn stress(&self, e: usize) -> [f64; 3] {
        let ue = element::displacements(self.u.as_flattened(), self.conn[e]);
        let s0 = self.s0.map_or([0.0; 3], |s| s[e]);
        element::stress(self.d, element::strain(&self.geo.grad(e), &ue), s0)
    }

    /// Nodal forces (fx1, fy1, fx2, fy2, fx3, fy3) of element `e`: [`TileKernel::stress`]
    /// then [`element::force`].
    #[inline(always)]
    pub(crate) fn force(&self, e: usize) -> [f64; 6] {
        element::force(&self.geo.grad(e), self.stress(e), self.geo.at(e))
    }

    /// One element, scalar.
    #[inline(always)]
    fn one(&self, e: usize, n0: u32, ft: &mut [[f64; 2]]) {
        let len = ft.len() as u32;
        let tri = self.conn[e];
        let f = self.force(e);
        for k in 0..3 {
            let l = tri[k].wrapping_sub(n0);
            if l < len {
                let o = &mut ft[l as usize];
                o[0] += f[2 * k];
                o[1] += f[2 * k + 1];
            }
        }
    }

    /// [`TileKernel::run_tile`] with the elements in SIMD lanes: aligned groups of eight in
    /// AVX-512 registers when `avx512`, then groups of four in AVX2 registers; the head and
    /// tail of each run that fill no group are scalar. Without AVX-512 every run goes through
    /// [`TileKernel::run_avx2`], the interior ones without the tile test; the AVX-512 path (not
    /// available on the machines where this change was measured) checks every run as before.
    ///
    /// # Safety
    /// The CPU must support AVX2, and AVX-512F when `avx512`; the interior flags as in
    /// [`TileKernel::run_tile`].
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn run_tile_simd<const AVX512: bool>(
        &self,
        runs: &[TileRun],
        n0: u32,
        ft: &mut [[f64; 2]],
    ) {
        for r in runs {
            let (a, b) = (r.start as usize, r.end as usize);
            if !AVX512 {
                // SAFETY: AVX2 is available; the nodes of an interior run lie in the tile
                // (caller's contract).
                unsafe {
                    if r.interior {
                        self.run_avx2::<true>(a, b, n0, ft)
                    } else {
                        self.run_avx2::<false>(a, b, n0, ft)
                    }
                };
                continue;
            }
            let head = a.next_multiple_of(4).min(b);
            for e in a..head {
                self.one(e, n0, ft);
            }
            let mut e = head;
            if e % LANES != 0 && e + 4 <= b {
                // SAFETY: AVX2 is available (caller's contract); `e` is a multiple of 4.
                unsafe { self.quad_avx2::<false>(e, n0, ft) };
                e += 4;
            }
            while e + LANES <= b {
                // SAFETY: AVX-512F is available; `e` is a multiple of 8.
                unsafe { self.octet_avx512(e, n0, ft) };
                e += LANES;
            }
            while e + 4 <= b {
                // SAFETY: AVX2 is available; `e` is a multiple of 4.
                unsafe { self.quad_avx2::<false>(e, n0, ft) };
                e += 4;
            }
            for e in e..b {
                self.one(e, n0, ft);
            }
        }
    }

    /// The elements `a..b` of one run: groups of four in AVX2 lanes, inlined into this loop,
    /// without the tile test when `INTERIOR` (the head and tail that fill no group scalar).
    ///
    /// # Safety
    /// The CPU must support AVX2; when `INTERIOR`, every node of the elements `a..b` lies in
    /// `n0..n0 + ft.len()`, and `n0 + ft.len() <= self.u.len()`.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn run_avx2<const INTERIOR: bool>(
        &self,
        a: usize,
        b: usize,
        n0: u32,
        ft: &mut [[f64; 2]],
    ) {
        debug_assert!(
            !INTERIOR
                || self.conn[a..b]
                    .iter()
                    .flatten()
                    .all(|&n| (n.wrapping_sub(n0) as usize) < ft.len()),
            "an interior run with a node outside its tile"
        );
        let head = a.next_multiple_of(4).min(b);
        for e in a..head {
            self.one(e, n0, ft);
        }
        let mut e = head;
        while e + 4 <= b {
            // SAFETY: AVX2 is available; `e` is a multiple of 4; when `INTERIOR`, the nodes
            // lie in the tile.
            unsafe { self.quad_avx2::<INTERIOR>(e, n0, ft) };
            e += 4;
        }
        for e in e..b {
            self.one(e, n0, ft);
        }
    }

    /// Elements in pairs of SSE2 lanes (the head and tail of each odd run scalar).
    ///
    /// # Safety
    /// The CPU must support SSE2 (every x86-64 CPU does).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "sse2")]
    unsafe fn run_tile_sse2(&self, runs: &[TileRun], n0: u32, ft: &mut [[f64; 2]]) {
        for r in runs {
            let (a, b) = (r.start as usize, r.end as usize);
            let head = a.next_multiple_of(2).min(b);
            for e in a..head {
                self.one(e, n0, ft);
            }
            let mut e = head;
            while e + 2 <= b {
                // SAFETY: SSE2 is available; `e` is even.
                unsafe { self.pair_sse2(e, n0, ft) };
                e += 2;
            }
            for e in e..b {
                self.one(e, n0, ft);
            }
        }
    }

    /// Elements `e, e + 1` (`e` even) in SSE2 lanes.
    ///
    /// # Safety
    /// The CPU must support SSE2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "sse2")]
    unsafe fn pair_sse2(&self, e: usize, n0: u32, ft: &mut [[f64; 2]]) {
        use std::arch::x86_64::*;
        let (blk, off, c) = self.prepare::<2, false>(e, n0, ft);
        let u = self.u;
        // SAFETY: every index of `c` is below `u.len()` (checked in `prepare`).
        let p = |j: usize, k: usize| unsafe {
            _mm_loadu_pd(u.get_unchecked(c[j][k] as usize).as_ptr())
        };
        // [x0, y0], [x1, y1] → [x0, x1], [y0, y1]
        let gather = |k: usize| {
            let (a, b) = (p(0, k), p(1, k));
            (_mm_unpacklo_pd(a, b), _mm_unpackhi_pd(a, b))
        };
        // SAFETY: `off` is even and the rows of a `GeoBlock` are 64-byte aligned `[f64; 8]`.
        let row = |r: &[f64; LANES]| unsafe { _mm_load_pd(r.as_ptr().add(off)) };
        let s0 = self.s0.map(|s| {
            let s = &s[e..e + 2];
            let lane = |i: usize| _mm_setr_pd(s[0][i], s[1][i]);
            [lane(0), lane(1), lane(2)]
        });
        let s0 = s0.unwrap_or([_mm_setzero_pd(); 3]);
        let d = self.d;
        let dd = [_mm_set1_pd(d.0), _mm_set1_pd(d.1), _mm_set1_pd(d.2)];
        let f = element_forces!(gather, row, blk, s0, dd, |x, y| _mm_mul_pd(x, y), |x, y| {
            _mm_add_pd(x, y)
        });
        // back to (fx, fy) pairs of element 0 (lo) and element 1 (hi)
        let lo = f.map(|(x, y)| _mm_unpacklo_pd(x, y));
        let hi = f.map(|(x, y)| _mm_unpackhi_pd(x, y));
        let pair = |j: usize, k: usize| if j == 0 { lo[k] } else { hi[k] };
        scatter!(c, n0, ft, pair, false);
    }

    /// [`TileKernel::run_tile_simd`] without AVX-512.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn run_tile_avx2(&self, runs: &[TileRun], n0: u32, ft: &mut [[f64; 2]]) {
        // SAFETY: forwarded contract.
        unsafe { self.run_tile_simd::<false>(runs, n0, ft) }
    }

    /// [`TileKernel::run_tile_simd`] with AVX-512.
    ///
    /// # Safety
    /// The CPU must support AVX2 and AVX-512F.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,avx512f")]
    unsafe fn run_tile_avx512(&self, runs: &[TileRun], n0: u32, ft: &mut [[f64; 2]]) {
        // SAFETY: forwarded contract.
        unsafe { self.run_tile_simd::<true>(runs, n0, ft) }
    }

    /// Block index, lane offset and the 4·k node indices of elements `e..e + n` (bounds
    /// checked once, or, for an interior group (`INTERIOR`), guaranteed by the caller: the
    /// highest node of the last element then stands for the group's), and software
    /// prefetches ahead (the hardware prefetcher alone leaves the
    /// single-thread kernel waiting): the geometry and connectivity streams (every line of
    /// both, [`PREFETCH_BYTES`] ahead), the displacements [`PREFETCH_NODES`] above the
    /// highest node of the group, and, near the end of the tile `ft` of nodes from `n0`, the
    /// forces of the next tile ([`NEXT_TILE_PART`]).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn prepare<const N: usize, const INTERIOR: bool>(
        &self,
        e: usize,
        n0: u32,
        ft: &[[f64; 2]],
    ) -> (&GeoBlock, usize, &[[u32; 3]; N]) {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let gp = self
            .geo
            .blocks
            .as_ptr()
            .cast::<i8>()
            .wrapping_add(e * size_of::<GeoBlock>() / LANES + PREFETCH_BYTES);
        let cp = self
            .conn
            .as_ptr()
            .cast::<i8>()
            .wrapping_add(12 * (e + PREFETCH_BYTES * LANES / size_of::<GeoBlock>()));
        // SAFETY: prefetches never fault and read nothing Rust can observe.
        unsafe {
            for off in (0..N * size_of::<GeoBlock>() / LANES).step_by(64) {
                _mm_prefetch::<_MM_HINT_T0>(gp.wrapping_add(off));
            }
            for off in (0..N * 12).step_by(64) {
                _mm_prefetch::<_MM_HINT_T0>(cp.wrapping_add(off));
            }
        }
        let c: &[[u32; 3]; N] = self.conn[e..e + N].try_into().expect("a group of elements");
        let top = if INTERIOR {
            c[N - 1].iter().fold(0, |m, &n| m.max(n))
        } else {
            let top = c.iter().flatten().fold(0, |m, &n| m.max(n));
            assert!((top as usize) < self.u.len(), "node index out of range");
            top
        };
        let up = self
            .u
            .as_ptr()
            .cast::<i8>()
            .wrapping_add(16 * (top as usize + PREFETCH_NODES));
        // SAFETY: as above (a hint only, the address may lie outside `u`).
        unsafe { _mm_prefetch::<_MM_HINT_T0>(up) };
        // the next tile's forces (see NEXT_TILE_PART), mapped from the position of `top`
        // in the last part of this tile
        let (l, len, k) = (top.wrapping_sub(n0) as usize, ft.len(), NEXT_TILE_PART);
        if l < len && l >= len - len / k {
            let q = ft
                .as_ptr()
                .cast::<i8>()
                .wrapping_add(16 * (len + k * (l - (len - len / k))));
            // SAFETY: as above.
            unsafe {
                for i in 0..k {
                    _mm_prefetch::<_MM_HINT_T0>(q.wrapping_add(64 * i));
                }
            }
        }
        (&self.geo.blocks[e / LANES], e % LANES, c)
    }

    /// Elements `e..e + 4` (`e` a multiple of 4) in AVX2 lanes; `INTERIOR`: no tile test.
    ///
    /// # Safety
    /// The CPU must support AVX2; when `INTERIOR`, every node of the four elements lies in
    /// `n0..n0 + ft.len()` and `n0 + ft.len() <= self.u.len()`.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn quad_avx2<const INTERIOR: bool>(&self, e: usize, n0: u32, ft: &mut [[f64; 2]]) {
        use std::arch::x86_64::*;
        let (blk, off, c) = self.prepare::<4, INTERIOR>(e, n0, ft);
        let u = self.u;
        // SAFETY: every index of `c` is below `u.len()` (checked in `prepare`; for an interior
        // group, the nodes lie in the tile and the tile within `u`: the caller's contract).
        let p = |j: usize, k: usize| unsafe {
            _mm_loadu_pd(u.get_unchecked(c[j][k] as usize).as_ptr())
        };
        // local node k of the four elements, one element per lane:
        // [x0, y0, x2, y2] and [x1, y1, x3, y3] → [x0, x1, x2, x3], [y0, y1, y2, y3]
        let gather = |k: usize| {
            let ac = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(p(0, k)), p(2, k));
            let bd = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(p(1, k)), p(3, k));
            (_mm256_unpacklo_pd(ac, bd), _mm256_unpackhi_pd(ac, bd))
        };
        // SAFETY: `off` is 0 or 4 and the rows of a `GeoBlock` are 64-byte aligned `[f64; 8]`.
        let row = |r: &[f64; LANES]| unsafe { _mm256_load_pd(r.as_ptr().add(off)) };
        let s0 = self.s0.map(|s| {
            let s = &s[e..e + 4];
            let lane = |i: usize| _mm256_setr_pd(s[0][i], s[1][i], s[2][i], s[3][i]);
            [lane(0), lane(1), lane(2)]
        });
        let s0 = s0.unwrap_or([_mm256_setzero_pd(); 3]);
        let d = self.d;
        let dd = [
            _mm256_set1_pd(d.0),
            _mm256_set1_pd(d.1),
            _mm256_set1_pd(d.2),
        ];
        let f = element_forces!(
            gather,
            row,
            blk,
            s0,
            dd,
            |x, y| _mm256_mul_pd(x, y),
            |x, y| _mm256_add_pd(x, y)
        );
        // back to (fx, fy) pairs: lo = [fx0, fy0, fx2, fy2], hi = [fx1, fy1, fx3, fy3]
        let lo = f.map(|(x, y)| _mm256_unpacklo_pd(x, y));
        let hi = f.map(|(x, y)| _mm256_unpackhi_pd(x, y));
        let pair = |j: usize, k: usize| match j {
            0 => _mm256_castpd256_pd128(lo[k]),
            1 => _mm256_castpd256_pd128(hi[k]),
            2 => _mm256_extractf128_pd::<1>(lo[k]),
            _ => _mm256_extractf128_pd::<1>(hi[k]),
        };
        scatter!(c, n0, ft, pair, INTERIOR);
    }

    /// Elements `e..e + 8` (`e` a multiple of 8) in AVX-512 lanes.
    ///
    /// # Safety
    /// The CPU must support AVX2 and AVX-512F.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,avx512f")]
    unsafe fn octet_avx512(&self, e: usize, n0: u32, ft: &mut [[f64; 2]]) {
        use std::arch::x86_64::*;
        let (blk, _, c) = self.prepare::<8, false>(e, n0, ft);
        let u = self.u;
        // SAFETY: every index of `c` is below `u.len()` (checked in `prepare`).
        let p = |j: usize, k: usize| unsafe {
            _mm_loadu_pd(u.get_unchecked(c[j][k] as usize).as_ptr())
        };
        let pair256 = |j: usize, m: usize, k: usize| {
            _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(p(j, k)), p(m, k))
        };
        // [x0, y0, x2, y2, x4, y4, x6, y6] and [x1, y1, x3, y3, ...] → [x0..x7], [y0..y7]
        let gather = |k: usize| {
            let even =
                _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(pair256(0, 2, k)), pair256(4, 6, k));
            let odd =
                _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(pair256(1, 3, k)), pair256(5, 7, k));
            (_mm512_unpacklo_pd(even, odd), _mm512_unpackhi_pd(even, odd))
        };
        // SAFETY: the rows of a `GeoBlock` are 64-byte aligned `[f64; 8]`.
        let row = |r: &[f64; LANES]| unsafe { _mm512_load_pd(r.as_ptr()) };
        let s0 = self.s0.map(|s| {
            let s = &s[e..e + LANES];
            let lane = |i: usize| {
                _mm512_setr_pd(
                    s[0][i], s[1][i], s[2][i], s[3][i], s[4][i], s[5][i], s[6][i], s[7][i],
                )
            };
            [lane(0), lane(1), lane(2)]
        });
        let s0 = s0.unwrap_or([_mm512_setzero_pd(); 3]);
        let d = self.d;
        let dd = [
            _mm512_set1_pd(d.0),
            _mm512_set1_pd(d.1),
            _mm512_set1_pd(d.2),
        ];
        let f = element_forces!(
            gather,
            row,
            blk,
            s0,
            dd,
            |x, y| _mm512_mul_pd(x, y),
            |x, y| _mm512_add_pd(x, y)
        );
        // lo = [fx0, fy0, fx2, fy2, fx4, fy4, fx6, fy6], hi = the odd elements
        let lo = f.map(|(x, y)| _mm512_unpacklo_pd(x, y));
        let hi = f.map(|(x, y)| _mm512_unpackhi_pd(x, y));
        let half = |v: __m512d, h: usize| match h {
            0 => _mm512_castpd512_pd256(v),
            _ => _mm512_extractf64x4_pd::<1>(v),
        };
        let pair = |j: usize, k: usize| {
            let v = half(if j.is_multiple_of(2) { lo[k] } else { hi[k] }, j / 4);
            match (j / 2) % 2 {
                0 => _mm256_castpd256_pd128(v),
                _ => _mm256_extractf128_pd::<1>(v),
            }
        };
        scatter!(c, n0, ft, pair, false);
    }
}

/// Forces (fx, fy) of local nodes 1–3 of a group of elements in SIMD lanes, with exactly the
/// operations of [`element::strain`], [`element::stress`] and [`element::force`] in the same
/// order.
#[cfg(target_arch = "x86_64")]
macro_rules! element_forces {
    ($gather:ident, $row:ident, $blk:ident, $s0:ident, $dd:ident, $mul:expr, $add:expr) => {{
        let (mul, add) = ($mul, $add);
        let (ux0, uy0) = $gather(0);
        let (ux1, uy1) = $gather(1);
        let (ux2, uy2) = $gather(2);
        let g = &$blk.g;
        let (b1, b2, b3) = ($row(&g[0]), $row(&g[1]), $row(&g[2]));
        let (c1, c2, c3) = ($row(&g[3]), $row(&g[4]), $row(&g[5]));
        let at = $row(&$blk.at);
        // element::strain
        let exx = add(add(mul(b1, ux0), mul(b2, ux1)), mul(b3, ux2));
        let eyy = add(add(mul(c1, uy0), mul(c2, uy1)), mul(c3, uy2));
        let gxy = add(
            add(
                add(
                    add(add(mul(c1, ux0), mul(c2, ux1)), mul(c3, ux2)),
                    mul(b1, uy0),
                ),
                mul(b2, uy1),
            ),
            mul(b3, uy2),
        );
        // element::stress
        let sxx = add(add(mul($dd[0], exx), mul($dd[1], eyy)), $s0[0]);
        let syy = add(add(mul($dd[1], exx), mul($dd[0], eyy)), $s0[1]);
        let sxy = add(mul($dd[2], gxy), $s0[2]);
        // element::force
        let fx = |b, c| mul(at, add(mul(b, sxx), mul(c, sxy)));
        let fy = |b, c| mul(at, add(mul(c, syy), mul(b, sxy)));
        [
            (fx(b1, c1), fy(b1, c1)),
            (fx(b2, c2), fy(b2, c2)),
            (fx(b3, c3), fy(b3, c3)),
        ]
    }};
}
#[cfg(target_arch = "x86_64")]
use element_forces;

/// Adds the force pairs `$pair(j, k)` of element j, local node k, to the tile in ascending
/// element order, as the scalar `o[0] += fx; o[1] += fy`: the nodes outside the tile skipped,
/// or, when `$interior` (every node of the group in the tile: the caller's contract), no test.
#[cfg(target_arch = "x86_64")]
macro_rules! scatter {
    ($c:ident, $n0:ident, $ft:ident, $pair:ident, $interior:expr) => {{
        let len = $ft.len() as u32;
        let base = $ft.as_mut_ptr().wrapping_sub($n0 as usize);
        for (j, tri) in $c.iter().enumerate() {
            for k in 0..3 {
                if $interior || tri[k].wrapping_sub($n0) < len {
                    let pr = $pair(j, k);
                    // SAFETY: node `tri[k]` lies in the tile (tested, or the caller's contract
                    // when `$interior`), so `o` points into `ft`, to a `[f64; 2]`.
                    unsafe {
                        let o = base.wrapping_add(tri[k] as usize).cast::<f64>();
                        _mm_storeu_pd(o, _mm_add_pd(_mm_loadu_pd(o), pr));
                    }
                }
            }
        }
    }};
}
#[cfg(target_arch = "x86_64")]
use scatter;

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The AVX2 path and the scalar path give bit-identical tile forces, with and without
    /// initial stress, for runs starting and ending off the block boundaries and nodes outside
    /// the tile (random geometry, displacements and connectivity), and for interior runs (all
    /// nodes in the tile: the AVX2 path's untested scatter) between them.
    #[test]
    fn vector_tile_kernel_equals_scalar_bit_for_bit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (ne, nn) = (203, 90);
        eprintln!("kernel test on {:?}", Simd::detect());
        let mut geo = Geometry::with_capacity(ne);
        let mut conn = vec![];
        // the tile is nodes 20..80; elements 30..110 but 70 and 71 lie inside it
        let inside = |e: usize| (30..110).contains(&e) && e != 70 && e != 71;
        for e in 0..ne {
            let g: [f64; 6] = std::array::from_fn(|_| rng.random::<f64>() * 200.0 - 100.0);
            geo.push(g, rng.random::<f64>() * 1e-3);
            let nodes = if inside(e) { 20..80 } else { 0..nn as u32 };
            let mut tri: [u32; 3] = std::array::from_fn(|_| rng.random_range(nodes.clone()));
            if e == 70 || e == 71 {
                tri[1] = 5; // outside the tile
            }
            conn.push(tri);
        }
        let u: Vec<[f64; 2]> = (0..nn)
            .map(|_| [rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5])
            .collect();
        let s0: Vec<[f64; 3]> = (0..ne)
            .map(|_| std::array::from_fn(|_| 1e6 * (rng.random::<f64>() - 0.5)))
            .collect();
        // heads and tails off the groups of 4 and 8, a lone group of 4 before groups of 8
        let els: Vec<u32> = [0..3, 5..17, 18..19, 21..120, 124..203]
            .into_iter()
            .flatten()
            .collect();
        let mut runs = vec![];
        append_tile_runs(&mut runs, &els, &conn, 20..80);
        let interior: Vec<_> = runs.iter().filter(|r| r.interior).collect();
        assert!(interior.iter().any(|r| r.start <= 30 && r.end == 70));
        assert!(interior.iter().any(|r| r.start == 72 && r.end >= 110));
        assert!(runs.iter().all(|r| {
            let all_in = conn[r.start as usize..r.end as usize]
                .iter()
                .flatten()
                .all(|&n| (20..80).contains(&n));
            r.interior == all_in
        }));
        for s0 in [None, Some(&s0[..])] {
            let k = TileKernel {
                d: (1.3e11, 4.1e10, 4.4e10),
                u: &u,
                conn: &conn,
                geo: &geo,
                s0,
            };
            let bits = |v: &[[f64; 2]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
            let run = |simd| {
                let mut ft = vec![[0.0; 2]; 60];
                // SAFETY: `append_tile_runs` flagged the runs from `conn` for this tile.
                unsafe { k.run_tile(&runs, 20, &mut ft, simd) };
                ft
            };
            let scalar = run(Simd::Scalar);
            assert!(scalar.iter().flatten().any(|&x| x != 0.0));
            // on a CPU without SSE2/AVX2/AVX-512 these fall back to the narrower paths
            assert_eq!(bits(&scalar), bits(&run(Simd::Sse2)));
            assert_eq!(bits(&scalar), bits(&run(Simd::Avx2)));
            assert_eq!(bits(&scalar), bits(&run(Simd::Avx512)));
        }
    }
}
