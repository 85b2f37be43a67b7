//! Fill-reducing orderings for the multifrontal factorisation.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::SymbolicSparseColMatRef;
use faer::sparse::linalg::amd;

use super::symbolic::Graph;
use super::upper_pattern;

/// Which symmetric ordering the symbolic analysis uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OrderingKind {
    /// Approximate minimum degree (Amestoy, Davis, Duff 1996, SIAM J.
    /// Matrix Anal. Appl. 17(4)), faer's implementation.
    #[default]
    Amd,
    /// The order of the input (e.g. the natural mesh order).
    Natural,
    /// [`OrderingKind::Amd`] or [`OrderingKind::Natural`], whichever the
    /// symbolic analysis predicts cheaper ([`super::FactorStats::cost`]);
    /// both are analysed, which costs one more symbolic analysis per
    /// pattern. On the lap-time KKT matrices the input (mesh) order wins
    /// for the trapezoidal scheme and AMD for Hermite-Simpson. With the
    /// parallel factorisation the bisection cut is a third candidate, and
    /// a cut no dearer than the natural order is taken without analysing
    /// AMD ([`super::Multifrontal::new_with`]).
    Cheapest,
    /// One level of nested dissection, then AMD on each part
    /// ([`bisection_orders`], the first): two independent subtrees for the two-way
    /// parallel factorisation. Falls back to AMD when the graph has no
    /// balanced level separator.
    Bisection,
}

/// `perm[new] = old` for the symmetric matrix with entries `entries`
/// (either triangle). [`OrderingKind::Cheapest`] needs the symbolic
/// analysis to decide ([`super::Multifrontal::new`]); here it means AMD.
pub fn order(dim: usize, entries: &[(usize, usize)], kind: OrderingKind) -> Vec<usize> {
    match kind {
        OrderingKind::Natural => (0..dim).collect(),
        OrderingKind::Amd | OrderingKind::Cheapest => amd_order(dim, entries),
        // The first of `bisection_orders` (parts alone), without building
        // the second.
        OrderingKind::Bisection => match Graph::new(dim, entries)
            .ok()
            .and_then(|graph| level_cut(&graph))
        {
            Some(parts) => order_parts(dim, entries, &parts, false),
            None => amd_order(dim, entries),
        },
    }
}

/// One level of nested dissection by a breadth-first level structure
/// (George and Liu 1981, "Computer Solution of Large Sparse Positive
/// Definite Systems", ch. 8: the level sets of a pseudo-peripheral root are
/// vertex separators): the parts before and after a small level near the
/// median are ordered by AMD each, the level last. The two parts are then
/// independent subtrees of the elimination tree, which the multifrontal
/// factorisation processes in parallel.
///
/// On the lap-time KKT matrices (a ring of mesh nodes: periodic boundary
/// conditions) the level structure from one node meets itself on the far
/// side of the ring, and a median level cuts it into two arcs. On a chain
/// (Bryson-Denham) it is the middle of the chain.
///
/// Each part is ordered by AMD in two ways, both returned (empty when the
/// graph is disconnected or no level with 40-60 % of the other vertices
/// before it is small, at most an eighth of them):
///
/// 1. the part alone;
/// 2. the part with the separator attached as a clique, the separator then
///    dropped from the order (an approximation of constrained AMD, which
///    faer lacks, when the separator has at most 512 vertices).
///    AMD on the part alone does not see that both ends of an arc touch
///    the separator, and how its order carries the separator's rows
///    through the arc's fronts is then up to its tie-breaking: on the
///    Hermite-Simpson Mugello KKT matrix the two arcs, which cost the same
///    alone (1.03e7 and 1.08e7 flops), took 41 % and 59 % of the work in
///    place, and the cut cost 5.12e7 against 4.82e7 for AMD on the whole
///    matrix; with the clique 49 % / 51 % and 4.72e7. On the trapezoidal
///    matrix the part alone is better (1.62e7 against 2.00e7), so the
///    symbolic analysis keeps the cheaper ([`super::Multifrontal::new_with`]).
pub fn bisection_orders(dim: usize, entries: &[(usize, usize)]) -> Vec<Vec<usize>> {
    match Graph::new(dim, entries) {
        Ok(graph) => bisection_candidates(&graph, entries, |perm| perm),
        Err(_) => Vec::new(),
    }
}

/// [`bisection_orders`] of the graph `graph` of `entries`, each passed to
/// `then` as soon as it is complete (the symbolic analysis partitions each
/// while the other is still being ordered). The AMD calls of the parts and
/// of the two candidates are independent tasks on the rayon pool.
pub(crate) fn bisection_candidates<T: Send>(
    graph: &Graph,
    entries: &[(usize, usize)],
    then: impl Fn(Vec<usize>) -> T + Sync,
) -> Vec<T> {
    let Some(parts) = level_cut(graph) else {
        return Vec::new();
    };
    let split = PartEntries::new(graph.dim(), entries, &parts);
    let sep = split.order(&parts, 2, false);
    let candidate = |clique: bool| {
        let (first, second) = rayon::join(
            || split.order(&parts, 0, clique),
            || split.order(&parts, 1, clique),
        );
        then([first, second, sep.clone()].concat())
    };
    if parts[2].len() <= MAX_CLIQUE {
        let (plain, clique) = rayon::join(|| candidate(false), || candidate(true));
        vec![plain, clique]
    } else {
        vec![candidate(false)]
    }
}

/// Largest separator attached as a clique by [`bisection_orders`] (its
/// `s (s - 1) / 2` edges join each part's AMD graph).
const MAX_CLIQUE: usize = 512;

/// The entries of a matrix sorted by the parts `[first, second, separator]`
/// of [`level_cut`], in the parts' own numbering: those inside each part,
/// and those between each of the first two and the separator.
struct PartEntries {
    inside: [Vec<(usize, usize)>; 3],
    /// `(index in the part, index in the separator)`
    to_separator: [Vec<(usize, usize)>; 2],
}

impl PartEntries {
    fn new(dim: usize, entries: &[(usize, usize)], parts: &[Vec<usize>; 3]) -> Self {
        let mut which = vec![0u8; dim];
        let mut local = vec![0usize; dim];
        for (i, part) in parts.iter().enumerate() {
            for (j, &v) in part.iter().enumerate() {
                which[v] = i as u8;
                local[v] = j;
            }
        }
        let mut inside: [Vec<(usize, usize)>; 3] = Default::default();
        let mut to_separator: [Vec<(usize, usize)>; 2] = Default::default();
        for &(r, c) in entries {
            let (wr, wc) = (which[r] as usize, which[c] as usize);
            if wr == wc {
                inside[wr].push((local[r], local[c]));
            } else if wc == 2 {
                to_separator[wr].push((local[r], local[c]));
            } else if wr == 2 {
                to_separator[wc].push((local[c], local[r]));
            }
            // (no entry joins the first part to the second: the separator
            // is a level of a breadth-first level structure)
        }
        Self {
            inside,
            to_separator,
        }
    }

    /// The AMD order of part `i` (vertex numbers of the whole matrix); with
    /// `clique`, of the part with the separator attached as a clique, the
    /// separator then dropped from the order (see [`bisection_orders`]).
    fn order(&self, parts: &[Vec<usize>; 3], i: usize, clique: bool) -> Vec<usize> {
        let part = &parts[i];
        let np = part.len();
        let attach = clique && i < 2;
        let ns = if attach { parts[2].len() } else { 0 };
        let sub = || {
            let none: &[(usize, usize)] = &[];
            let (cross, sep) = if attach {
                (&self.to_separator[i][..], &self.inside[2][..])
            } else {
                (none, none)
            };
            self.inside[i]
                .iter()
                .copied()
                .chain(cross.iter().map(move |&(a, b)| (a, np + b)))
                .chain(sep.iter().map(move |&(a, b)| (np + a, np + b)))
                .chain((0..ns).flat_map(move |a| (0..a).map(move |b| (np + b, np + a))))
        };
        let n_sub = np + ns;
        let (cp, ri) = upper_pattern(n_sub, sub);
        amd_of_pattern(n_sub, &cp, &ri)
            .into_iter()
            .filter(|&j| j < np)
            .map(|j| part[j])
            .collect()
    }
}

/// `[first, second, separator]` ordered one after the other, each part by
/// AMD (with `clique`, seeing the separator as a clique; see
/// [`bisection_orders`]), the separator by AMD alone.
fn order_parts(
    dim: usize,
    entries: &[(usize, usize)],
    parts: &[Vec<usize>; 3],
    clique: bool,
) -> Vec<usize> {
    let split = PartEntries::new(dim, entries, parts);
    [
        split.order(parts, 0, clique),
        split.order(parts, 1, clique),
        split.order(parts, 2, false),
    ]
    .concat()
}

/// The vertices before, after and in the separating level of a
/// breadth-first level structure from a pseudo-peripheral root (see
/// [`bisection_orders`]).
fn level_cut(graph: &Graph) -> Option<[Vec<usize>; 3]> {
    let dim = graph.dim();
    if dim < 64 {
        return None;
    }
    let mut level = vec![usize::MAX; dim];
    let mut queue = Vec::with_capacity(dim);
    let mut bfs = |root: usize, level: &mut Vec<usize>| -> (usize, usize) {
        level.fill(usize::MAX);
        queue.clear();
        queue.push(root);
        level[root] = 0;
        let mut head = 0;
        while head < queue.len() {
            let v = queue[head];
            head += 1;
            for w in graph.neighbours(v) {
                if level[w] == usize::MAX {
                    level[w] = level[v] + 1;
                    queue.push(w);
                }
            }
        }
        (queue.len(), *queue.last().expect("root is queued"))
    };
    // Two sweeps towards a pseudo-peripheral root.
    let (reached, far) = bfs(0, &mut level);
    if reached < dim {
        return None;
    }
    bfs(far, &mut level);
    let depth = level.iter().copied().max().unwrap_or(0) + 1;
    let mut count = vec![0usize; depth];
    for &l in &level {
        count[l] += 1;
    }
    // The smallest level whose vertices before it are 47-53 % of the rest
    // (40-60 % if none is small), the most balanced of those.
    let pick = |tol: f64| {
        let mut best: Option<(usize, usize, f64)> = None;
        let mut below = 0usize;
        for (l, &c) in count.iter().enumerate() {
            let above = dim - below - c;
            let share = below as f64 / (below + above).max(1) as f64;
            let off = (share - 0.5).abs();
            if off <= tol && best.is_none_or(|(_, bc, bo)| c < bc || (c == bc && off < bo)) {
                best = Some((l, c, off));
            }
            below += c;
        }
        best.filter(|&(_, c, _)| c <= dim / 8)
    };
    let best = pick(0.03)
        .filter(|&(_, c, _)| c <= dim / 64)
        .or_else(|| pick(0.1));
    // Both parts hold at least 40 % of the other vertices (hence a quarter
    // of all) by the choice of the level.
    let (sep, _, _) = best?;
    Some([
        (0..dim).filter(|&v| level[v] < sep).collect(),
        (0..dim).filter(|&v| level[v] > sep).collect(),
        (0..dim).filter(|&v| level[v] == sep).collect(),
    ])
}

fn amd_order(dim: usize, entries: &[(usize, usize)]) -> Vec<usize> {
    let (cp, ri) = upper_pattern(dim, || entries.iter().copied());
    amd_of_pattern(dim, &cp, &ri)
}

/// AMD of the symmetric matrix whose upper triangle has the pattern `(cp,
/// ri)` (rows sorted and unique within columns).
fn amd_of_pattern(dim: usize, cp: &[usize], ri: &[usize]) -> Vec<usize> {
    let nnz = ri.len();
    let a = SymbolicSparseColMatRef::new_checked(dim, dim, cp, None, ri);
    let mut perm = vec![0usize; dim];
    let mut perm_inv = vec![0usize; dim];
    let mut buf = MemBuffer::new(amd::order_scratch::<usize>(dim, nnz));
    match amd::order(
        &mut perm,
        &mut perm_inv,
        a,
        amd::Control::default(),
        MemStack::new(&mut buf),
    ) {
        Ok(_) => perm,
        // Only index overflow can fail; the natural order is then still valid.
        Err(_) => (0..dim).collect(),
    }
}
