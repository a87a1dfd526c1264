//! Nested-dissection fill-reducing ordering of a sparse symmetric matrix from
//! its pattern alone (FE exports carry no coordinates), in the manner of
//! METIS's NodeND (Karypis & Kumar 1998): DOFs with identical couplings (the
//! 4 DOFs of a plate node) are merged into weighted vertices; the graph is
//! bisected by a vertex separator found at the coarsest of a hierarchy of
//! heavy-edge matchings (greedy growing from several seeds) and refined on
//! the way back by node Fiduccia–Mattheyses moves; both halves are ordered
//! recursively and the separator numbered after them; parts of at most
//! [`LEAF`] vertices are ordered by AMD.

use std::collections::BinaryHeap;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::amd;
use faer::sparse::SymbolicSparseColMatRef;

use super::rng::SplitMix64;
use crate::{LinalgError, Result};

/// Parts of at most this many (merged) vertices are ordered by AMD: below
/// it a separator saves less fill than minimum degree finds.
const LEAF: usize = 200;
/// Coarsening stops at this many vertices (or when a matching shrinks the
/// graph by less than 10 %).
const COARSEST: usize = 120;
/// Seeds tried for the initial separator on the coarsest graph.
const SEEDS: usize = 6;
/// Each half may hold at most this fraction of the weight.
const MAX_SIDE: f64 = 0.6;
/// Fiduccia–Mattheyses passes per level, at most.
const PASSES: usize = 6;

/// Adjacency (CSR, no self loops) with vertex and edge weights.
struct Graph {
    xadj: Vec<usize>,
    adj: Vec<usize>,
    ewgt: Vec<u64>,
    vwgt: Vec<u64>,
}

impl Graph {
    fn n(&self) -> usize {
        self.vwgt.len()
    }

    fn nbrs(&self, v: usize) -> &[usize] {
        &self.adj[self.xadj[v]..self.xadj[v + 1]]
    }

    fn edges(&self, v: usize) -> impl Iterator<Item = (usize, u64)> + '_ {
        let r = self.xadj[v]..self.xadj[v + 1];
        self.adj[r.clone()]
            .iter()
            .copied()
            .zip(self.ewgt[r].iter().copied())
    }

    fn total(&self) -> u64 {
        self.vwgt.iter().sum()
    }

    /// The subgraph induced by `verts` (local numbering in their order).
    /// `local` is scratch of length n filled with `usize::MAX`, left so.
    fn induced(&self, verts: &[usize], local: &mut [usize]) -> Graph {
        for (i, &v) in verts.iter().enumerate() {
            local[v] = i;
        }
        let mut xadj = Vec::with_capacity(verts.len() + 1);
        xadj.push(0);
        let (mut adj, mut ewgt) = (Vec::new(), Vec::new());
        for &v in verts {
            for (u, w) in self.edges(v) {
                if local[u] != usize::MAX {
                    adj.push(local[u]);
                    ewgt.push(w);
                }
            }
            xadj.push(adj.len());
        }
        let vwgt = verts.iter().map(|&v| self.vwgt[v]).collect();
        for &v in verts {
            local[v] = usize::MAX;
        }
        Graph {
            xadj,
            adj,
            ewgt,
            vwgt,
        }
    }
}

/// Deterministic choices, so the same matrix always gets the same ordering.
type Rng = SplitMix64;

impl SplitMix64 {
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    fn shuffled(&mut self, n: usize) -> Vec<usize> {
        let mut p: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            p.swap(i, self.below(i + 1));
        }
        p
    }
}

/// A nested-dissection ordering of the symmetric matrix whose lower
/// triangle (i > j) has the pattern `a`: `order[k]` is the row/column put
/// in position k (faer's forward permutation).
///
/// Errors: out of memory for AMD's workspace on a part.
pub fn nested_dissection(a: SymbolicSparseColMatRef<'_, usize>) -> Result<Vec<usize>> {
    let n = a.nrows();
    let (graph, members) = compressed_graph(a);
    let mut order = Vec::with_capacity(graph.n());
    let ids: Vec<usize> = (0..graph.n()).collect();
    let mut local = vec![usize::MAX; graph.n()];
    let mut rng = SplitMix64(0x0dd_5eed_2026);
    dissect(&graph, &ids, &mut local, &mut rng, &mut order)?;
    let mut out = Vec::with_capacity(n);
    for v in order {
        out.extend_from_slice(&members[v]);
    }
    Ok(out)
}

/// The symmetric adjacency of the lower triangle of `a`, with the rows of
/// identical closed neighbourhoods merged into one vertex weighted by their
/// count; and the rows of each merged vertex.
fn compressed_graph(a: SymbolicSparseColMatRef<'_, usize>) -> (Graph, Vec<Vec<usize>>) {
    let n = a.nrows();
    let mut deg = vec![0usize; n];
    for j in 0..a.ncols() {
        for i in a.row_idx_of_col(j).filter(|&i| i > j) {
            deg[i] += 1;
            deg[j] += 1;
        }
    }
    let mut xadj = vec![0usize; n + 1];
    for v in 0..n {
        xadj[v + 1] = xadj[v] + deg[v];
    }
    let mut fill = xadj[..n].to_vec();
    let mut adj = vec![0usize; xadj[n]];
    for j in 0..a.ncols() {
        for i in a.row_idx_of_col(j).filter(|&i| i > j) {
            adj[fill[i]] = j;
            fill[i] += 1;
            adj[fill[j]] = i;
            fill[j] += 1;
        }
    }
    // Filled column by column, a row's list is its columns j < v ascending,
    // then column v's rows i > v: sorted already when A's row indices are
    // (faer's usually are), which saves a sort of every row.
    for v in 0..n {
        let row = &mut adj[xadj[v]..xadj[v + 1]];
        if !row.is_sorted() {
            row.sort_unstable();
        }
    }
    // Rows with equal closed neighbourhoods: same degree and hash, then
    // compared exactly.
    let mix = |v: usize| {
        (v as u64 + 1)
            .wrapping_mul(0x9e37_79b9_7f4a_7c15)
            .rotate_left(29)
    };
    let hash: Vec<u64> = (0..n)
        .map(|v| {
            adj[xadj[v]..xadj[v + 1]]
                .iter()
                .fold(mix(v), |h, &u| h.wrapping_add(mix(u)))
        })
        .collect();
    // Sorted as a vector of keys: a key closure would read deg and hash at
    // random on every comparison.
    let mut keyed: Vec<(usize, u64, usize)> = (0..n).map(|v| (deg[v], hash[v], v)).collect();
    keyed.sort_unstable();
    let by_key: Vec<usize> = keyed.into_iter().map(|(_, _, v)| v).collect();
    let closed = |v: usize| {
        let mut c = adj[xadj[v]..xadj[v + 1]].to_vec();
        let at = c.partition_point(|&u| u < v);
        c.insert(at, v);
        c
    };
    let mut group = vec![usize::MAX; n];
    let mut members: Vec<Vec<usize>> = Vec::new();
    let mut start = 0;
    while start < n {
        let key = |v: usize| (deg[v], hash[v]);
        let mut end = start + 1;
        while end < n && key(by_key[end]) == key(by_key[start]) {
            end += 1;
        }
        let run = &by_key[start..end];
        for (x, &v) in run.iter().enumerate() {
            if group[v] != usize::MAX {
                continue;
            }
            let g = members.len();
            group[v] = g;
            let mut mem = vec![v];
            if run.len() > 1 {
                let cv = closed(v);
                for &u in &run[x + 1..] {
                    if group[u] == usize::MAX && closed(u) == cv {
                        group[u] = g;
                        mem.push(u);
                    }
                }
            }
            mem.sort_unstable();
            members.push(mem);
        }
        start = end;
    }
    // Merged vertices in the order of their first row, so that the graph
    // keeps the matrix's locality.
    members.sort_unstable_by_key(|m| m[0]);
    for (g, mem) in members.iter().enumerate() {
        for &v in mem {
            group[v] = g;
        }
    }
    let ng = members.len();
    let mut gx = Vec::with_capacity(ng + 1);
    gx.push(0);
    let (mut gadj, mut gw) = (Vec::new(), Vec::new());
    let mut seen = vec![usize::MAX; ng];
    for (g, mem) in members.iter().enumerate() {
        seen[g] = g;
        for &u in &adj[xadj[mem[0]]..xadj[mem[0] + 1]] {
            let h = group[u];
            if seen[h] != g {
                seen[h] = g;
                gadj.push(h);
                gw.push((mem.len() * members[h].len()) as u64);
            }
        }
        gx.push(gadj.len());
    }
    let vwgt = members.iter().map(|m| m.len() as u64).collect();
    (
        Graph {
            xadj: gx,
            adj: gadj,
            ewgt: gw,
            vwgt,
        },
        members,
    )
}

/// Appends to `order` the vertices `ids` of `g` (its vertex i is `ids[i]`)
/// in nested-dissection order.
fn dissect(
    g: &Graph,
    ids: &[usize],
    local: &mut Vec<usize>,
    rng: &mut Rng,
    order: &mut Vec<usize>,
) -> Result<()> {
    let n = g.n();
    if n <= LEAF {
        return amd_order(g, ids, order);
    }
    let side = bisect(g, rng);
    let part = |s: u8| (0..n).filter(|&v| side[v] == s).collect::<Vec<_>>();
    let (a, b) = (part(0), part(1));
    if a.is_empty() || b.is_empty() {
        // No useful separator (a dense block): minimum degree does as well.
        return amd_order(g, ids, order);
    }
    if local.len() < n {
        local.resize(n, usize::MAX);
    }
    for half in [a, b] {
        let sub = g.induced(&half, local);
        let sub_ids: Vec<usize> = half.iter().map(|&v| ids[v]).collect();
        let mut sub_local = Vec::new();
        dissect(&sub, &sub_ids, &mut sub_local, rng, order)?;
    }
    order.extend((0..n).filter(|&v| side[v] == 2).map(|v| ids[v]));
    Ok(())
}

/// Appends the vertices of `g` in faer's AMD order.
fn amd_order(g: &Graph, ids: &[usize], order: &mut Vec<usize>) -> Result<()> {
    let n = g.n();
    if n <= 2 {
        order.extend_from_slice(ids);
        return Ok(());
    }
    let pattern = SymbolicSparseColMatRef::new_checked(n, n, &g.xadj, None, &g.adj);
    let (mut perm, mut inv) = (vec![0usize; n], vec![0usize; n]);
    let req = amd::order_maybe_unsorted_scratch::<usize>(n, g.adj.len());
    let oom = LinalgError::OutOfMemory {
        what: "the nested-dissection ordering",
    };
    let mut buf = MemBuffer::try_new(req).map_err(|_| oom.clone())?;
    amd::order_maybe_unsorted(
        &mut perm,
        &mut inv,
        pattern,
        amd::Control::default(),
        MemStack::new(&mut buf),
    )
    .map_err(|_| oom)?;
    order.extend(perm.iter().map(|&v| ids[v]));
    Ok(())
}

/// A vertex separator of `g`: 0 and 1 for the halves, 2 for the separator.
fn bisect(g: &Graph, rng: &mut Rng) -> Vec<u8> {
    let mut levels: Vec<(Graph, Vec<usize>)> = Vec::new();
    loop {
        let cur = levels.last().map_or(g, |l| &l.0);
        if cur.n() <= COARSEST {
            break;
        }
        let (cmap, coarse) = coarsen(cur, rng);
        if coarse.n() * 10 > cur.n() * 9 {
            break;
        }
        levels.push((coarse, cmap));
    }
    let coarsest = levels.last().map_or(g, |l| &l.0);
    let mut side = initial_separator(coarsest, rng);
    for k in (0..levels.len()).rev() {
        let fine = if k == 0 { g } else { &levels[k - 1].0 };
        let cmap = &levels[k].1;
        side = (0..fine.n()).map(|v| side[cmap[v]]).collect();
        refine(fine, &mut side);
    }
    side
}

/// Heavy-edge matching (vertices visited in random order): the coarse map
/// fine → coarse and the coarse graph.
fn coarsen(g: &Graph, rng: &mut Rng) -> (Vec<usize>, Graph) {
    let n = g.n();
    let max_w = (3 * g.total() / (2 * COARSEST as u64)).max(1);
    let mut mate = vec![usize::MAX; n];
    for v in rng.shuffled(n) {
        if mate[v] != usize::MAX {
            continue;
        }
        let mut best = v;
        let mut best_w = 0;
        for (u, w) in g.edges(v) {
            if mate[u] == usize::MAX && u != v && w > best_w && g.vwgt[u] + g.vwgt[v] <= max_w {
                best = u;
                best_w = w;
            }
        }
        mate[v] = best;
        mate[best] = v;
    }
    let mut cmap = vec![usize::MAX; n];
    let mut nc = 0;
    for v in 0..n {
        if cmap[v] == usize::MAX {
            cmap[v] = nc;
            cmap[mate[v]] = nc;
            nc += 1;
        }
    }
    let mut xadj = Vec::with_capacity(nc + 1);
    xadj.push(0);
    let (mut adj, mut ewgt) = (Vec::new(), Vec::new());
    let mut vwgt = vec![0u64; nc];
    let mut pos = vec![usize::MAX; nc];
    let mut c = 0;
    for v in 0..n {
        if cmap[v] != c {
            continue;
        }
        let start = adj.len();
        let pair = if mate[v] == v { [v, v] } else { [v, mate[v]] };
        for (k, &x) in pair.iter().enumerate() {
            if k == 1 && x == pair[0] {
                break;
            }
            vwgt[c] += g.vwgt[x];
            for (u, w) in g.edges(x) {
                let cu = cmap[u];
                if cu == c {
                    continue;
                }
                if pos[cu] == usize::MAX || pos[cu] < start {
                    pos[cu] = adj.len();
                    adj.push(cu);
                    ewgt.push(w);
                } else {
                    ewgt[pos[cu]] += w;
                }
            }
        }
        xadj.push(adj.len());
        c += 1;
    }
    (
        cmap,
        Graph {
            xadj,
            adj,
            ewgt,
            vwgt,
        },
    )
}

/// The best of [`SEEDS`] separators grown from random seeds: a breadth-first
/// region takes half the weight, its outer boundary is the separator, then
/// refined.
fn initial_separator(g: &Graph, rng: &mut Rng) -> Vec<u8> {
    let n = g.n();
    let half = g.total() / 2;
    let mut best: Option<(u64, Vec<u8>)> = None;
    for _ in 0..SEEDS {
        let mut side = vec![1u8; n];
        let mut grown = 0u64;
        let mut queue = std::collections::VecDeque::new();
        let mut next_seed = rng.shuffled(n).into_iter();
        while grown < half {
            let v = match queue.pop_front() {
                Some(v) => v,
                None => match next_seed.find(|&s| side[s] == 1) {
                    Some(s) => s,
                    None => break,
                },
            };
            if side[v] != 1 {
                continue;
            }
            side[v] = 0;
            grown += g.vwgt[v];
            queue.extend(g.nbrs(v).iter().copied().filter(|&u| side[u] == 1));
        }
        for v in 0..n {
            if side[v] == 1 && g.nbrs(v).iter().any(|&u| side[u] == 0) {
                side[v] = 2;
            }
        }
        refine(g, &mut side);
        let sep: u64 = (0..n).filter(|&v| side[v] == 2).map(|v| g.vwgt[v]).sum();
        if best.as_ref().is_none_or(|(s, _)| sep < *s) {
            best = Some((sep, side));
        }
    }
    best.map_or_else(|| vec![0; n], |(_, s)| s)
}

/// Node Fiduccia–Mattheyses refinement of the separator in `side`: moves a
/// separator vertex into a half (pulling its neighbours of the other half
/// into the separator) by best gain, each vertex once a pass, within the
/// balance [`MAX_SIDE`], and keeps the best prefix of the moves.
fn refine(g: &Graph, side: &mut [u8]) {
    let n = g.n();
    let total = g.total();
    let max_side = ((MAX_SIDE * total as f64) as u64).max(1);
    let limit = (n / 100).max(100);
    // gain of moving separator vertex v to half s.
    let gain = |side: &[u8], v: usize, s: u8| -> i64 {
        let pulled: u64 = g
            .nbrs(v)
            .iter()
            .filter(|&&u| side[u] == 1 - s)
            .map(|&u| g.vwgt[u])
            .sum();
        g.vwgt[v] as i64 - pulled as i64
    };
    let mut stamp = vec![0u32; n];
    let mut locked = vec![false; n];
    for _ in 0..PASSES {
        let mut pw = [0u64; 3];
        for v in 0..n {
            pw[side[v] as usize] += g.vwgt[v];
        }
        let start_sep = pw[2];
        let mut heaps: [BinaryHeap<(i64, u64, usize, u32)>; 2] =
            [BinaryHeap::new(), BinaryHeap::new()];
        locked.iter_mut().for_each(|l| *l = false);
        let push = |heaps: &mut [BinaryHeap<(i64, u64, usize, u32)>; 2],
                    stamp: &mut [u32],
                    rng: &mut u64,
                    side: &[u8],
                    v: usize| {
            stamp[v] = stamp[v].wrapping_add(1);
            for s in 0..2u8 {
                *rng = rng.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
                heaps[s as usize].push((gain(side, v, s), *rng >> 33, v, stamp[v]));
            }
        };
        let mut tie = 0x2545_f491_4f6c_dd1du64;
        for v in 0..n {
            if side[v] == 2 {
                push(&mut heaps, &mut stamp, &mut tie, side, v);
            }
        }
        let mut log: Vec<(usize, u8)> = Vec::new();
        let (mut best_sep, mut best_len) = (pw[2], 0);
        let mut best_bal = pw[0].max(pw[1]);
        let mut since = 0;
        loop {
            // The valid top of each heap.
            let mut top = [None, None];
            for s in 0..2 {
                while let Some(&(gn, _, v, st)) = heaps[s].peek() {
                    if locked[v] || side[v] != 2 || st != stamp[v] {
                        heaps[s].pop();
                        continue;
                    }
                    if pw[s] + g.vwgt[v] <= max_side {
                        top[s] = Some((gn, v));
                    }
                    break;
                }
            }
            let s = match (top[0], top[1]) {
                (None, None) => break,
                (Some(_), None) => 0,
                (None, Some(_)) => 1,
                (Some((g0, _)), Some((g1, _))) => {
                    if g0 > g1 || (g0 == g1 && pw[0] <= pw[1]) {
                        0
                    } else {
                        1
                    }
                }
            };
            let Some((_, v)) = top[s] else { break };
            heaps[s].pop();
            let other = 1 - s as u8;
            locked[v] = true;
            log.push((v, 2));
            side[v] = s as u8;
            pw[2] -= g.vwgt[v];
            pw[s] += g.vwgt[v];
            let mut touched: Vec<usize> = Vec::new();
            for &u in g.nbrs(v) {
                if side[u] == other {
                    log.push((u, other));
                    side[u] = 2;
                    pw[other as usize] -= g.vwgt[u];
                    pw[2] += g.vwgt[u];
                    touched.push(u);
                    touched.extend(g.nbrs(u).iter().copied().filter(|&x| side[x] == 2));
                } else if side[u] == 2 {
                    touched.push(u);
                }
            }
            for x in touched {
                if side[x] == 2 && !locked[x] {
                    push(&mut heaps, &mut stamp, &mut tie, side, x);
                }
            }
            let bal = pw[0].max(pw[1]);
            if pw[2] < best_sep || (pw[2] == best_sep && bal < best_bal) {
                best_sep = pw[2];
                best_bal = bal;
                best_len = log.len();
                since = 0;
            } else {
                since += 1;
                if since > limit {
                    break;
                }
            }
        }
        for &(v, old) in log[best_len..].iter().rev() {
            side[v] = old;
        }
        if best_sep >= start_sep {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::{SparseColMat, Triplet};

    /// The 5-point Laplacian pattern of an nx × ny grid (lower triangle and
    /// diagonal), with `dofs` coupled DOFs a node.
    fn grid(nx: usize, ny: usize, dofs: usize) -> SparseColMat<usize, f64> {
        let node = |i: usize, j: usize| j * nx + i;
        let mut t = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let mut nb = vec![node(i, j)];
                if i + 1 < nx {
                    nb.push(node(i + 1, j));
                }
                if j + 1 < ny {
                    nb.push(node(i, j + 1));
                }
                for &b in &nb {
                    for p in 0..dofs {
                        for q in 0..dofs {
                            let (r, c) = (b * dofs + p, node(i, j) * dofs + q);
                            if r >= c {
                                t.push(Triplet::new(r, c, 1.0));
                            } else {
                                t.push(Triplet::new(c, r, 1.0));
                            }
                        }
                    }
                }
            }
        }
        let n = nx * ny * dofs;
        SparseColMat::try_new_from_triplets(n, n, &t).expect("valid")
    }

    fn is_permutation(p: &[usize], n: usize) -> bool {
        let mut seen = vec![false; n];
        p.len() == n
            && p.iter()
                .all(|&i| i < n && !std::mem::replace(&mut seen[i], true))
    }

    #[test]
    fn orders_every_row_once() {
        for (nx, ny, d) in [(1, 1, 1), (3, 2, 1), (40, 30, 1), (25, 25, 4), (300, 2, 2)] {
            let a = grid(nx, ny, d);
            let p = nested_dissection(a.symbolic()).expect("ordering");
            assert!(is_permutation(&p, nx * ny * d), "{nx}×{ny}×{d}");
        }
    }

    #[test]
    fn merges_the_dofs_of_a_node() {
        let (graph, members) = compressed_graph(grid(5, 4, 3).symbolic());
        assert_eq!(graph.n(), 20);
        assert!(members.iter().all(|m| m.len() == 3 && m[1] == m[0] + 1));
        assert_eq!(graph.total(), 60);
    }

    #[test]
    fn separates_a_grid_by_a_short_line() {
        // A 60 × 40 grid: the best separator is one of its 40-node columns.
        let a = grid(60, 40, 1);
        let (graph, _) = compressed_graph(a.symbolic());
        let side = bisect(&graph, &mut SplitMix64(1));
        let w = |s: u8| side.iter().filter(|&&x| x == s).count();
        assert!(w(2) <= 48, "separator of {}", w(2));
        assert!(w(0) as f64 <= MAX_SIDE * 2400.0 && w(1) as f64 <= MAX_SIDE * 2400.0);
        // A separator: no edge joins the halves.
        for v in 0..graph.n() {
            for &u in graph.nbrs(v) {
                assert!(!(side[v] == 0 && side[u] == 1), "edge {v}–{u} crosses");
            }
        }
    }
}
