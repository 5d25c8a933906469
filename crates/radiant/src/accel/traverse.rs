//! Traversal of the [`Bvh`], one ray at a time or a stream of rays walked
//! together: a stack of children still to visit, nearest first, with the
//! node and block tests of a [`Kernels`] implementation. Every kernel set returns the same bits, and the order
//! of visits depends on those bits only, so the portable kernels (the slow
//! twin) and the SIMD ones give bit-identical hits.

use super::block::{BlockRay, LANES, TriangleBlock};
use super::bvh::Bvh;
use super::kernels::Kernels;
use super::triangle::TriangleHit;
use super::wide::{self, LEAF, WIDTH, WideSlabRay};
use super::{Hit, Ray};
use std::mem::MaybeUninit;

/// Entries held on the call stack before the traversal spills to the heap.
const STACK_SIZE: usize = 64;

/// Relative slack of the pruning by distance: a box entered up to this
/// fraction behind the closest hit so far is still opened. The entry
/// distance and the triangle's `t` are rounded differently (a few ulps
/// apart where the triangle touches the box, as at the corner of two
/// walls), and pruning at the exact `t` then loses the closer of two
/// nearly tied hits; 2^-16 is about 500 ulps and costs no measurable time.
const PRUNE_SLACK: f32 = 1.0 / 65536.0;

/// The distance up to which boxes are opened when the closest hit so far
/// lies at `t_max`.
#[inline(always)]
fn prune_limit(t_max: f32) -> f32 {
    t_max + t_max.abs() * PRUNE_SLACK
}

/// Rays a stream query walks at once, one step each in turn, so that the
/// cache miss of one ray's next node overlaps the work on the others
/// (4, 8 and 16 measured: 8 and 16 alike, 4 gains 20 % less).
const GROUP: usize = 8;

/// Trees smaller than this are walked one ray after the other even in a
/// stream: they stay in the per-core cache (1 MiB here), there is no miss
/// to overlap, and interleaving cost the Cornell box's diffuse and shadow
/// rays 10-25 %.
const INTERLEAVE_MIN_BYTES: usize = 1 << 20;

/// What a walk does at the leaves it reaches: [`Closest`] or [`Any`].
pub(super) trait Query: Default {
    type Answer;

    /// Tests a leaf's blocks (with the lanes in use), shrinking `t_max`
    /// to a hit found; true ends the walk.
    fn leaf<'a, K: Kernels>(
        &mut self,
        kernels: K,
        ray: &BlockRay,
        blocks: impl Iterator<Item = (&'a TriangleBlock, usize)>,
        t_max: &mut f32,
    ) -> bool;

    /// The answer once the walk is over.
    fn answer(&self) -> Self::Answer;
}

/// The closest hit: its triangle id and hit.
#[derive(Default)]
pub(super) struct Closest(Option<(u32, TriangleHit)>);

impl Query for Closest {
    type Answer = Option<Hit>;

    #[inline(always)]
    fn leaf<'a, K: Kernels>(
        &mut self,
        kernels: K,
        ray: &BlockRay,
        blocks: impl Iterator<Item = (&'a TriangleBlock, usize)>,
        t_max: &mut f32,
    ) -> bool {
        for (block, n) in blocks {
            if let Some((lane, h)) = kernels.closest(ray, block, n, *t_max) {
                *t_max = h.t;
                self.0 = Some((block.id[lane], h));
            }
        }
        false
    }

    #[inline(always)]
    fn answer(&self) -> Option<Hit> {
        self.0.map(|(triangle, h)| Hit { t: h.t, triangle, u: h.u, v: h.v })
    }
}

/// Whether anything is hit.
#[derive(Default)]
pub(super) struct Any(bool);

impl Query for Any {
    type Answer = bool;

    #[inline(always)]
    fn leaf<'a, K: Kernels>(
        &mut self,
        kernels: K,
        ray: &BlockRay,
        mut blocks: impl Iterator<Item = (&'a TriangleBlock, usize)>,
        t_max: &mut f32,
    ) -> bool {
        self.0 = blocks.any(|(block, n)| kernels.any(ray, block, n, *t_max));
        self.0
    }

    #[inline(always)]
    fn answer(&self) -> bool {
        self.0
    }
}

/// The constants of one ray's traversal: its kernels and per-ray test
/// constants.
#[derive(Clone, Copy, Default)]
struct Walker<K> {
    kernels: K,
    slab: WideSlabRay,
    block: BlockRay,
}

/// Where one ray's traversal stands: the node or leaf to visit next, the
/// distance limit, and the query's state; the children waiting are on a
/// [`Stack`] beside it (farthest first, with their entry distances). Kept
/// apart from the stack so that a single ray's position lives in registers.
#[derive(Default)]
struct Position<Q> {
    t_max: f32,
    next: Option<(u32, f32)>,
    query: Q,
}

impl<K: Kernels> Walker<K> {
    /// The walker and start of `ray`; `None` when the ray hits nothing (see
    /// [`BlockRay::new`]), the answer then being the query's default.
    #[inline(always)]
    fn start<Q: Query>(kernels: K, bvh: &Bvh, ray: &Ray) -> Option<(Walker<K>, Position<Q>)> {
        let block = BlockRay::new(ray.origin, ray.direction, ray.t_min)?;
        let walker = Walker { kernels, slab: WideSlabRay::new(ray), block };
        let next = (!bvh.is_empty()).then_some((bvh.root, ray.t_min));
        Some((walker, Position { t_max: ray.t_max, next, query: Q::default() }))
    }

    /// Visits one node or leaf; false once the walk is over. The boxes of
    /// a node's children are tested together, the nearest child hit is
    /// visited next and the others are pushed; an entry behind the closest
    /// hit found since is dropped unvisited.
    #[inline(always)]
    fn step<Q: Query>(&self, bvh: &Bvh, at: &mut Position<Q>, stack: &mut Stack) -> bool {
        let Some((child, t_enter)) = at.next.take().or_else(|| stack.pop()) else { return false };
        if t_enter > prune_limit(at.t_max) {
            return true;
        }
        if child & LEAF != 0 {
            let (first, count) = wide::leaf_range(child);
            if at.query.leaf(self.kernels, &self.block, bvh.leaf_blocks(first, count), &mut at.t_max) {
                stack.clear();
                return false;
            }
            return true;
        }
        let node = &bvh.nodes[child as usize];
        let (enter, mut mask) = self.kernels.node(&self.slab, node, prune_limit(at.t_max));
        if mask == 0 {
            return true;
        }
        if mask & (mask - 1) == 0 {
            let lane = mask.trailing_zeros() as usize;
            bvh.prefetch(node.child[lane]);
            at.next = Some((node.child[lane], enter[lane]));
            return true;
        }
        // Insertion sort of the hits in lane order, farthest first.
        let mut order = [(0u32, 0f32); WIDTH];
        let mut n = 0;
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let mut k = n;
            while k > 0 && order[k - 1].1 < enter[lane] {
                order[k] = order[k - 1];
                k -= 1;
            }
            order[k] = (node.child[lane], enter[lane]);
            n += 1;
        }
        for &(c, _) in &order[..n] {
            bvh.prefetch(c);
        }
        for &(c, t) in &order[..n - 1] {
            stack.push(c, t);
        }
        at.next = Some(order[n - 1]);
        true
    }
}

/// One ray of a stream in progress: its index, walker, position, stack.
struct Slot<K, Q> {
    ray: usize,
    walker: Walker<K>,
    at: Position<Q>,
    stack: Stack,
}

impl Bvh {
    /// Starts fetching a child's node or first block into the cache, so
    /// that the misses of the children waiting on the stack overlap.
    #[inline(always)]
    fn prefetch(&self, child: u32) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
            let (p, lines) = if child & LEAF != 0 {
                (self.blocks.as_ptr().wrapping_add(wide::leaf_range(child).0) as *const i8, 3)
            } else {
                (self.nodes.as_ptr().wrapping_add(child as usize) as *const i8, 4)
            };
            for k in 0..lines {
                // SAFETY: a prefetch never faults, whatever the address.
                unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(64 * k)) };
            }
        }
    }

    /// The blocks of the leaf whose first block is `first`, each with the
    /// number of lanes in use.
    #[inline(always)]
    fn leaf_blocks(&self, first: usize, count: usize) -> impl Iterator<Item = (&TriangleBlock, usize)> {
        (0..count.div_ceil(LANES)).map(
            #[inline(always)]
            move |b| (&self.blocks[first + b], (count - b * LANES).min(LANES)),
        )
    }

    /// The answer of query `Q` for one ray with `kernels`.
    #[inline(always)]
    pub(super) fn query<K: Kernels, Q: Query>(&self, kernels: K, ray: &Ray) -> Q::Answer {
        let Some((walker, mut at)) = Walker::start::<Q>(kernels, self, ray) else {
            return Q::default().answer();
        };
        let mut stack = Stack::new();
        while walker.step(self, &mut at, &mut stack) {}
        at.query.answer()
    }

    /// `answers[i]`: the answer of query `Q` for `rays[i]`, the rays walked
    /// [`GROUP`] at a time, one step each in turn (in trees of at least
    /// [`INTERLEAVE_MIN_BYTES`]). The steps of one ray are those of
    /// [`Bvh::query`], so the answers are the same.
    #[inline(always)]
    pub(super) fn query_many<K: Kernels, Q: Query>(
        &self,
        kernels: K,
        rays: &[Ray],
        answers: &mut [Q::Answer],
    ) {
        assert_eq!(rays.len(), answers.len(), "one answer per ray");
        if self.memory_bytes() < INTERLEAVE_MIN_BYTES {
            for (ray, answer) in rays.iter().zip(answers) {
                *answer = self.query::<K, Q>(kernels, ray);
            }
            return;
        }
        const IDLE: usize = usize::MAX;
        let mut slots: [Slot<K, Q>; GROUP] = std::array::from_fn(|_| Slot {
            ray: IDLE,
            walker: Walker { kernels, slab: WideSlabRay::default(), block: BlockRay::default() },
            at: Position::default(),
            stack: Stack::new(),
        });
        let mut pending = 0;
        // Starts the next ray that has a walk in `slot`; false, and the
        // slot idle, when none is left.
        let mut start = |slot: &mut Slot<K, Q>, answers: &mut [Q::Answer]| {
            while pending < rays.len() {
                let i = pending;
                pending += 1;
                if let Some((walker, at)) = Walker::start::<Q>(kernels, self, &rays[i]) {
                    (slot.ray, slot.walker, slot.at) = (i, walker, at);
                    slot.stack.clear();
                    return true;
                }
                answers[i] = Q::default().answer();
            }
            slot.ray = IDLE;
            false
        };
        let mut active = 0;
        for slot in &mut slots {
            active += start(slot, answers) as usize;
        }
        while active > 0 {
            for slot in &mut slots {
                if slot.ray != IDLE && !slot.walker.step(self, &mut slot.at, &mut slot.stack) {
                    answers[slot.ray] = slot.at.query.answer();
                    if !start(slot, answers) {
                        active -= 1;
                    }
                }
            }
        }
    }
}

/// The traversal stack: a fixed array, spilling to the heap only for trees
/// deeper than this scene's usual (the builder bounds the depth anyway).
/// The array is left uninitialised: zeroing its 512 bytes was a `memset`
/// call per ray, 5 % of the time on the Cornell box.
struct Stack {
    fixed: [MaybeUninit<(u32, f32)>; STACK_SIZE],
    /// Entries `fixed[..top]` are initialised.
    top: usize,
    spill: Vec<(u32, f32)>,
}

impl Stack {
    #[inline(always)]
    fn new() -> Stack {
        Stack { fixed: [MaybeUninit::uninit(); STACK_SIZE], top: 0, spill: Vec::new() }
    }

    #[inline(always)]
    fn push(&mut self, child: u32, t: f32) {
        if self.top < STACK_SIZE {
            self.fixed[self.top].write((child, t));
            self.top += 1;
        } else {
            self.spill.push((child, t));
        }
    }

    #[inline(always)]
    fn clear(&mut self) {
        self.top = 0;
        self.spill.clear();
    }

    #[inline(always)]
    fn pop(&mut self) -> Option<(u32, f32)> {
        if let Some(e) = self.spill.pop() {
            return Some(e);
        }
        if self.top == 0 {
            return None;
        }
        self.top -= 1;
        // SAFETY: entries below the old `top` were written by `push`.
        Some(unsafe { self.fixed[self.top].assume_init() })
    }
}
