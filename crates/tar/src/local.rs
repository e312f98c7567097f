//! Route improvement: insert, drop and swap waypoints, and 2-opt on the order, accepting a
//! move whenever it lowers the objective's cost (first improvement). Used by all four
//! metaheuristics when `improve` is on (the default); off reproduces the thesis as written.
//!
//! On a sparse network (every waypoint has at most [`NEAR`] neighbours, as the thesis's
//! networks do) every move is tried, 2-opt in lexicographic order. On a dense one (an
//! orienteering instance's complete graph) the candidates come from the neighbour lists: a new
//! edge joins a waypoint to one of its `NEAR` nearest, and 2-opt, when no edge carries weight,
//! tries only moves whose first new edge is shorter than the edge it replaces (every improving
//! move has one), so a pass costs O(m·NEAR) instead of O(m²) or O(m·n).

use crate::context::TarContext;

/// `(neighbour, edge)`.
type Hop = (usize, usize);
/// A route's `(time, weight, cost)`.
type State = (f64, f64, f64);
/// A 2-opt move reversing `r[i..=j]`: `(i, j, state after it)`.
type TwoOpt = (usize, usize, State);

impl TarContext<'_> {
    fn valid_len(&self, route_len: usize) -> bool {
        // A closed tour is either [S] or has at least two waypoints between its ends.
        !self.closed || route_len == 1 || route_len >= 4
    }

    /// Improves a feasible route until no move lowers its cost (bounded passes).
    pub fn improve_route(&self, mut r: Vec<usize>) -> Vec<usize> {
        if r.len() < 2 && !self.closed {
            return r;
        }
        let (mut t, mut w) = self.time_weight(&r);
        let mut cost = self.cost_of(t, w);
        let mut on_route = vec![false; self.n];
        for &v in &r {
            on_route[v] = true;
        }
        let mut pos = Vec::new();
        let budget = self.budget * (1.0 + 1e-12);
        let limit = 8 * self.n + 16;
        let mut improvements = 0;
        let mut inserted_last = false;
        // Dense networks: the neighbour lists until they offer no move, then one pass over
        // every move (`full`: begun at the improvement count `full_at`, so any improvement
        // ends it) before the route counts as improved.
        let mut full_at = None;
        'outer: while improvements < limit {
            let full = !self.dense || full_at == Some(improvements);
            let m = r.len();
            // 2-opt: reverse r[i..=j].
            let found = if full {
                self.two_opt_full(&r, &mut pos, (t, w, cost), budget)
            } else if inserted_last {
                None
            } else {
                self.two_opt_near(&r, &mut pos, (t, w, cost), budget)
            };
            if let Some((i, j, (nt, nw, nc))) = found {
                r[i..=j].reverse();
                (t, w, cost) = (nt, nw, nc);
                improvements += 1;
                continue 'outer;
            }
            // Insert the off-route waypoint that lowers the cost most per second it costs
            // (best ratio over all positions: the classic orienteering insertion).
            let mut best_ins: Option<(usize, usize, f64, f64, f64, f64)> = None;
            if self.valid_len(m + 1) {
                // Inserting v between a and b over edges e1 = (a, v), e2 = (v, b) in place of
                // o = (a, b): its (time, weight, cost) and gain per second, if it keeps the
                // budget and lowers the cost.
                let insertion = |v: usize, e1: usize, e2: usize, o: usize| {
                    let dt = self.edge_time[e1] + self.edge_time[e2] + self.node_time[v]
                        - self.edge_time[o];
                    let nt = t + dt;
                    if nt > budget {
                        return None;
                    }
                    let nw = w + self.edge_weight[e1] + self.edge_weight[e2] + self.node_weight[v]
                        - self.edge_weight[o];
                    let nc = self.cost_of(nt, nw);
                    (nc < cost - 1e-12).then(|| (nt, nw, nc, (cost - nc) / dt.max(1e-9)))
                };
                for i in 0..m.saturating_sub(1) {
                    let (a, b) = (r[i], r[i + 1]);
                    let Some(o) = self.edge(a, b) else { continue };
                    if full && self.dense {
                        // Every off-route neighbour of a, nearest first, until the insertion
                        // bound rules out the rest; the best ratio, ties to the place in a's
                        // adjacency — the move the scan of the whole adjacency picks.
                        let mut here: Option<(usize, usize, f64, f64, f64, f64)> = None;
                        // Added time ≥ 2 t(a, v) − 2 t(a, b) − δ + least node time.
                        let reach = self.reach(budget - t + 2.0 * self.edge_time[o]);
                        for (v, e1, e2, idx) in self.nearest_off_route(a, b, reach, &on_route) {
                            if let Some((nt, nw, nc, ratio)) = insertion(v, e1, e2, o) {
                                if here.is_none_or(|h| ratio > h.5 || (ratio == h.5 && idx < h.1)) {
                                    here = Some((v, idx, nt, nw, nc, ratio));
                                }
                            }
                        }
                        if let Some((v, _, nt, nw, nc, ratio)) = here {
                            if best_ins.is_none_or(|bi| ratio > bi.5) {
                                best_ins = Some((i, v, nt, nw, nc, ratio));
                            }
                        }
                        continue;
                    }
                    for (v, e1, e2) in self.between(a, b, full) {
                        if on_route[v] {
                            continue;
                        }
                        if let Some((nt, nw, nc, ratio)) = insertion(v, e1, e2, o) {
                            if best_ins.is_none_or(|bi| ratio > bi.5) {
                                best_ins = Some((i, v, nt, nw, nc, ratio));
                            }
                        }
                    }
                }
            }
            if let Some((i, v, nt, nw, nc, _)) = best_ins {
                r.insert(i + 1, v);
                on_route[v] = true;
                (t, w, cost) = (nt, nw, nc);
                improvements += 1;
                inserted_last = self.dense;
                continue 'outer;
            }
            if inserted_last {
                inserted_last = false;
                continue 'outer;
            }
            // Closed tour [S]: open it with a triangle S–u–v–S.
            if self.closed && m == 1 {
                let s = r[0];
                for &(u, e1) in &self.adjacency[s] {
                    for &(v, e2) in &self.adjacency[u] {
                        if v == s {
                            continue;
                        }
                        let Some(e3) = self.edge(v, s) else { continue };
                        let nt = t
                            + self.edge_time[e1]
                            + self.edge_time[e2]
                            + self.edge_time[e3]
                            + self.node_time[u]
                            + self.node_time[v];
                        let nw = w
                            + self.edge_weight[e1]
                            + self.edge_weight[e2]
                            + self.edge_weight[e3]
                            + self.node_weight[u]
                            + self.node_weight[v];
                        let nc = self.cost_of(nt, nw);
                        if nt <= budget && nc < cost - 1e-12 {
                            r = vec![s, u, v, s];
                            on_route[u] = true;
                            on_route[v] = true;
                            (t, w, cost) = (nt, nw, nc);
                            improvements += 1;
                            continue 'outer;
                        }
                    }
                }
            }
            for i in 1..m.saturating_sub(1) {
                let (a, x, b) = (r[i - 1], r[i], r[i + 1]);
                let (Some(o1), Some(o2)) = (self.edge(a, x), self.edge(x, b)) else {
                    continue;
                };
                let base_t = t - self.edge_time[o1] - self.edge_time[o2] - self.node_time[x];
                let base_w = w - self.edge_weight[o1] - self.edge_weight[o2] - self.node_weight[x];
                // Drop x.
                if let Some(e) = self.edge(a, b) {
                    if self.valid_len(m - 1) && a != b {
                        let (nt, nw) = (base_t + self.edge_time[e], base_w + self.edge_weight[e]);
                        let nc = self.cost_of(nt, nw);
                        if nt <= budget && nc < cost - 1e-12 {
                            r.remove(i);
                            on_route[x] = false;
                            (t, w, cost) = (nt, nw, nc);
                            improvements += 1;
                            continue 'outer;
                        }
                    }
                }
                // Swap x for an off-route waypoint: the first that keeps the budget and lowers
                // the cost, in the order of a's adjacency.
                let swap = |v: usize, e1: usize, e2: usize| {
                    let nt = base_t + self.edge_time[e1] + self.edge_time[e2] + self.node_time[v];
                    let nw =
                        base_w + self.edge_weight[e1] + self.edge_weight[e2] + self.node_weight[v];
                    let nc = self.cost_of(nt, nw);
                    (nt <= budget && nc < cost - 1e-12).then_some((nt, nw, nc))
                };
                let found = if full && self.dense {
                    // Nearest first until the bound rules out the rest (time ≥ base + 2 t(a, v)
                    // − t(a, b) − δ + least node time; no bound without the edge (a, b)); the
                    // first in adjacency order among those that improve.
                    let reach = self.edge(a, b).map_or(f64::INFINITY, |o| {
                        self.reach(budget - base_t + self.edge_time[o])
                    });
                    self.nearest_off_route(a, b, reach, &on_route)
                        .filter_map(|(v, e1, e2, idx)| swap(v, e1, e2).map(|s| (idx, v, s)))
                        .min_by_key(|&(idx, _, _)| idx)
                        .map(|(_, v, s)| (v, s))
                } else {
                    self.between(a, b, full)
                        .filter(|&(v, _, _)| !on_route[v])
                        .find_map(|(v, e1, e2)| swap(v, e1, e2).map(|s| (v, s)))
                };
                if let Some((v, (nt, nw, nc))) = found {
                    r[i] = v;
                    on_route[x] = false;
                    on_route[v] = true;
                    (t, w, cost) = (nt, nw, nc);
                    improvements += 1;
                    continue 'outer;
                }
            }
            if !full {
                full_at = Some(improvements);
                continue 'outer;
            }
            break;
        }
        r
    }

    /// Iterated local search from a route (the *polish*, `tar.polish_rounds`; docs/MODEL.md
    /// "Route polish"). Each round perturbs the best route so far and improves the result
    /// ([`improve_route`](Self::improve_route): 2-opt, insertion by ratio, drops and swaps),
    /// which replaces the best when its cost is lower. The perturbation removes a run of
    /// consecutive waypoints — at most a quarter of the route, its place uniform — and rejoins
    /// the ends by their edge, or by the fastest path over waypoints off the route when they
    /// have none. On a sparse network every other round is instead a *kick*: a run of any
    /// length (none, or the whole route) is replaced by the fastest way through a waypoint off
    /// the route drawn at random, which reaches the parts of the network that insertions
    /// between neighbours never do. Stops after `rounds` rounds or `idle` rounds in a row
    /// without a better route. The draws come from `seed` alone, so the result does not
    /// depend on threads.
    pub fn polish_route(
        &self,
        route: Vec<usize>,
        rounds: usize,
        idle: usize,
        seed: u64,
    ) -> Vec<usize> {
        use rand::RngExt as _;
        let mut best = route;
        let (t, w) = self.time_weight(&best);
        if t > self.budget * (1.0 + 1e-12) {
            return best;
        }
        let mut best_cost = self.cost_of(t, w);
        let mut rng = armsp_metaheur::rng::seeded(seed);
        let mut since = 0;
        for _ in 0..rounds {
            // Interior waypoints only: the ends stay.
            let inner = best.len().saturating_sub(2);
            if since >= idle || (inner == 0 && self.dense) || best.len() < 2 {
                break;
            }
            // On a sparse network every other round is a kick: any run of the route (the whole
            // of it, or none) is replaced by a way through a waypoint off the route drawn at
            // random (a far part of the network, which insertions between neighbours never
            // reach). Else a run of at most a quarter of the route is removed and the ends
            // rejoined by their edge, or by the fastest path over waypoints off the rest of
            // the route when they have none.
            let kick = !self.dense && rng.random_bool(0.5);
            let len = if kick {
                rng.random_range(0..=inner)
            } else if inner == 0 {
                since += 1;
                continue;
            } else {
                rng.random_range(1..=(inner / 4).max(1))
            };
            let at = 1 + rng.random_range(0..=inner - len);
            let mut r = best.clone();
            r.drain(at..at + len);
            let via = kick
                .then(|| {
                    let mut on = vec![false; self.n];
                    for &v in &r {
                        on[v] = true;
                    }
                    let off: Vec<usize> = (0..self.n).filter(|&v| !on[v]).collect();
                    (!off.is_empty()).then(|| off[rng.random_range(0..off.len())])
                })
                .flatten();
            if via.is_some() || self.edge(r[at - 1], r[at]).is_none() {
                match self.detour(&r, at, via) {
                    Some(path) => {
                        r.splice(at..at, path);
                    }
                    None => {
                        since += 1;
                        continue;
                    }
                }
            }
            let (t, _) = self.time_weight(&r);
            if !self.valid_len(r.len()) || t > self.budget * (1.0 + 1e-12) {
                since += 1;
                continue;
            }
            let r = self.improve_route(r);
            let (t, w) = self.time_weight(&r);
            let cost = self.cost_of(t, w);
            if t <= self.budget * (1.0 + 1e-12) && cost < best_cost - 1e-12 {
                best = r;
                best_cost = cost;
                since = 0;
            } else {
                since += 1;
            }
        }
        best
    }

    /// The waypoints strictly between `r[at - 1]` and `r[at]` on the fastest way joining them
    /// over waypoints not on `r` — through waypoint `via` when given (a waypoint off `r`) —
    /// or `None` when there is none.
    fn detour(&self, r: &[usize], at: usize, via: Option<usize>) -> Option<Vec<usize>> {
        let (a, b) = (r[at - 1], r[at]);
        let mut blocked = vec![false; self.n];
        for &v in r {
            blocked[v] = true;
        }
        match via {
            None => self.fastest_path(a, b, &mut blocked),
            Some(v) => {
                let mut first = self.fastest_path(a, v, &mut blocked)?;
                for &u in &first {
                    blocked[u] = true;
                }
                first.push(v);
                blocked[v] = true;
                let second = self.fastest_path(v, b, &mut blocked)?;
                first.extend(second);
                Some(first)
            }
        }
    }

    /// The waypoints strictly between `a` and `b` on the fastest path joining them over
    /// waypoints not `blocked` (Dijkstra on edge times plus waypoint durations; `b` may be
    /// blocked, it is the end); `None` when there is none.
    fn fastest_path(&self, a: usize, b: usize, blocked: &mut [bool]) -> Option<Vec<usize>> {
        use std::cmp::Reverse;
        use std::collections::BinaryHeap;
        let b_was = std::mem::replace(&mut blocked[b], false);
        let mut dist = vec![f64::INFINITY; self.n];
        let mut prev = vec![usize::MAX; self.n];
        let mut heap = BinaryHeap::new();
        dist[a] = 0.0;
        heap.push(Reverse((Ordered(0.0), a)));
        while let Some(Reverse((Ordered(d), u))) = heap.pop() {
            if d > dist[u] {
                continue;
            }
            if u == b {
                break;
            }
            for &(v, e) in &self.adjacency[u] {
                if blocked[v] {
                    continue;
                }
                let nd = d + self.edge_time[e] + if v == b { 0.0 } else { self.node_time[v] };
                if nd < dist[v] {
                    dist[v] = nd;
                    prev[v] = u;
                    heap.push(Reverse((Ordered(nd), v)));
                }
            }
        }
        blocked[b] = b_was;
        if !dist[b].is_finite() {
            return None;
        }
        let mut path = Vec::new();
        let mut v = prev[b];
        while v != a {
            path.push(v);
            v = prev[v];
        }
        path.reverse();
        Some(path)
    }

    /// The longest edge `(a, v)` a move can use when the time it adds is at least
    /// `2 t(a, v) − room` (the triangle inequality up to [`TarContext::triangle_slack`] and
    /// the least node time folded in here) and must stay within the budget: `room` is the
    /// budget left plus what the bound subtracts. A margin covers rounding, so an edge past it
    /// can never fit.
    fn reach(&self, room: f64) -> f64 {
        let margin = 1e-9 * (self.budget.abs() + room.abs() + 1.0);
        (room + self.triangle_slack - self.node_time_floor) / 2.0 + margin
    }

    /// Dense networks: the off-route neighbours `v` of `a` that also neighbour `b`, nearest to
    /// `a` first, as `(v, edge (a, v), edge (v, b), place in a's adjacency)`, up to the first
    /// edge longer than `reach`.
    fn nearest_off_route<'s>(
        &'s self,
        a: usize,
        b: usize,
        reach: f64,
        on_route: &'s [bool],
    ) -> impl Iterator<Item = (usize, usize, usize, usize)> + 's {
        self.by_time[a]
            .iter()
            .take_while(move |&&(_, e1, _)| self.edge_time[e1] <= reach)
            .filter(move |&&(v, _, _)| !on_route[v])
            .filter_map(move |&(v, e1, idx)| Some((v, e1, self.edge(v, b)?, idx)))
    }

    /// Off-route candidates `(v, edge a–v, edge v–b)` for a waypoint between `a` and `b`: the
    /// neighbours of `a` adjacent to `b` — on a dense network, unless `full`, only the near
    /// neighbours of `a` and of `b` (a waypoint may then appear twice; the moves are the same).
    fn between(
        &self,
        a: usize,
        b: usize,
        full: bool,
    ) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        let none: &[Hop] = &[];
        let (from_a, from_b): (&[Hop], &[Hop]) = if full {
            (&self.adjacency[a], none)
        } else if self.dense {
            (&self.near[a], &self.near[b])
        } else {
            (&self.near[a], none)
        };
        let from_a = from_a
            .iter()
            .filter_map(move |&(v, e1)| Some((v, e1, self.edge(v, b)?)));
        from_a.chain(
            from_b
                .iter()
                .filter_map(move |&(v, e2)| Some((v, self.edge(a, v)?, e2))),
        )
    }

    /// The 2-opt move reversing `r[i..=j]`, if it keeps the budget and lowers the cost: its
    /// new time, weight and cost.
    #[inline]
    fn two_opt_gain(
        &self,
        r: &[usize],
        i: usize,
        j: usize,
        (t, w, cost): State,
        budget: f64,
    ) -> Option<State> {
        let (a, b, c, d) = (r[i - 1], r[i], r[j], r[j + 1]);
        let (e1, e2) = (self.edge(a, c)?, self.edge(b, d)?);
        let (o1, o2) = (self.edge(a, b)?, self.edge(c, d)?);
        let nt =
            t + self.edge_time[e1] + self.edge_time[e2] - self.edge_time[o1] - self.edge_time[o2];
        let nw = w + self.edge_weight[e1] + self.edge_weight[e2]
            - self.edge_weight[o1]
            - self.edge_weight[o2];
        let nc = self.cost_of(nt, nw);
        (nt <= budget && nc < cost - 1e-12).then_some((nt, nw, nc))
    }

    /// The first improving 2-opt move in lexicographic `(i, j)` order. A move needs the edge
    /// `(r[i-1], r[j])`, so on a sparse network only the neighbours of `r[i-1]` on the route
    /// are tried as `r[j]`, the smallest improving `j` kept: the same move as the scan of every
    /// pair, in O(m·degree). On a dense network every pair is scanned (the neighbours would
    /// be all waypoints).
    fn two_opt_full(
        &self,
        r: &[usize],
        pos: &mut Vec<usize>,
        state: State,
        budget: f64,
    ) -> Option<TwoOpt> {
        let m = r.len();
        if self.dense {
            for i in 1..m.saturating_sub(1) {
                for j in i + 1..m - 1 {
                    if let Some(new) = self.two_opt_gain(r, i, j, state, budget) {
                        return Some((i, j, new));
                    }
                }
            }
            return None;
        }
        if m < 4 {
            return None;
        }
        index_route(pos, self.n, r);
        for i in 1..m - 1 {
            let mut first: Option<TwoOpt> = None;
            for &(c, _) in &self.adjacency[r[i - 1]] {
                let j = pos[c];
                if j == usize::MAX || j <= i || j > m - 2 || first.is_some_and(|f| f.1 < j) {
                    continue;
                }
                if let Some(new) = self.two_opt_gain(r, i, j, state, budget) {
                    first = Some((i, j, new));
                }
            }
            if first.is_some() {
                return first;
            }
        }
        None
    }

    /// The first improving 2-opt move found through the neighbour lists (dense networks).
    /// The move reversing `r[p+1..=q]` replaces edges `(r[p], r[p+1])` and `(r[q], r[q+1])`
    /// by `(r[p], r[q])` and `(r[p+1], r[q+1])`; when it shortens the route, one new edge is
    /// shorter than the old edge at its end, so each waypoint looks for the other end among
    /// its nearest — forwards past its successor, backwards past its predecessor.
    fn two_opt_near(
        &self,
        r: &[usize],
        pos: &mut Vec<usize>,
        state: State,
        budget: f64,
    ) -> Option<TwoOpt> {
        let m = r.len();
        if m < 4 {
            return None;
        }
        index_route(pos, self.n, r);
        let prune = !self.edge_weighted;
        for p in 0..m - 1 {
            let (x, succ) = (r[p], r[p + 1]);
            let limit = self
                .edge(x, succ)
                .map_or(f64::INFINITY, |k| self.edge_time[k]);
            // Forwards: new edge (x = r[p], y = r[q]) with q ≥ p + 2.
            for &(y, k) in &self.near[x] {
                if prune && self.edge_time[k] >= limit {
                    break;
                }
                let q = pos[y];
                if q == usize::MAX || q < p + 2 || q > m - 2 {
                    continue;
                }
                if let Some(new) = self.two_opt_gain(r, p + 1, q, state, budget) {
                    return Some((p + 1, q, new));
                }
            }
            // Backwards: new edge (succ = r[p+1] as r[q+1], y = r[p'+1]) with p' + 1 ≤ p - 1.
            let s = p + 1;
            for &(y, k) in &self.near[succ] {
                if prune && self.edge_time[k] >= limit {
                    break;
                }
                let q1 = pos[y];
                if q1 == usize::MAX || q1 == 0 || q1 + 2 > s {
                    continue;
                }
                if let Some(new) = self.two_opt_gain(r, q1, s - 1, state, budget) {
                    return Some((q1, s - 1, new));
                }
            }
        }
        None
    }
}

/// A finite `f64` ordered for the heap of [`TarContext::detour`].
#[derive(Debug, Clone, Copy)]
struct Ordered(f64);

impl PartialEq for Ordered {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other).is_eq()
    }
}

impl Eq for Ordered {}

impl PartialOrd for Ordered {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Ordered {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// `pos[v]` = the index of waypoint `v` on route `r` (`usize::MAX` when off it; a closed
/// tour's start at 0), the route's last waypoint left out (no move starts after it).
fn index_route(pos: &mut Vec<usize>, n: usize, r: &[usize]) {
    pos.clear();
    pos.resize(n, usize::MAX);
    for (k, &v) in r.iter().enumerate().take(r.len().saturating_sub(1)) {
        pos[v] = k;
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;
    use crate::decode::Decoder;
    use crate::objective::Objective;
    use armsp_environment::network::{Network, NetworkFile};

    /// 14 waypoints on a ring, each joined to its two neighbours either side (degree 4), with
    /// a task on every third edge: a sparse network.
    fn ring() -> Network {
        let n = 14;
        let nodes: Vec<String> = (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                format!(
                    r#"{{"id": {i}, "x": {:.3}, "y": {:.3}}}"#,
                    500.0 * a.cos(),
                    400.0 * a.sin()
                )
            })
            .collect();
        let mut edges = Vec::new();
        for i in 0..n {
            for k in [1, 2] {
                let task = if (i + k) % 3 == 0 {
                    r#", "task": {"value": 3}"#
                } else {
                    ""
                };
                edges.push(format!(r#"{{"from": {i}, "to": {}{task}}}"#, (i + k) % n));
            }
        }
        let json = format!(
            r#"{{"speed_mps": 1, "budget_s": 100000, "start": 0, "destination": 7, "nodes": [{}], "edges": [{}]}}"#,
            nodes.join(","),
            edges.join(",")
        );
        let file: NetworkFile = serde_json::from_str(&json).unwrap();
        Network::from_file(&file).unwrap()
    }

    /// The sparse 2-opt finds the same first move as the scan of every `(i, j)` pair, on 500
    /// random walks of the ring (improving moves included: they must be found, not only
    /// agreed on as absent).
    #[test]
    fn sparse_two_opt_is_the_lexicographic_scan() {
        let net = ring();
        let ctx = TarContext::new(&net, Objective::default(), Decoder::BudgetAware, true);
        assert!(!ctx.dense);
        let mut seed: u64 = 7;
        let mut next = |k: usize| {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((seed >> 33) as usize) % k
        };
        let (mut found, mut pos) = (0, Vec::new());
        for _ in 0..500 {
            let mut r = vec![0];
            let mut seen = vec![false; ctx.n];
            seen[0] = true;
            let len = 3 + next(10);
            while r.len() < len {
                let cur = *r.last().unwrap();
                let free: Vec<usize> = ctx.adjacency[cur]
                    .iter()
                    .map(|&(v, _)| v)
                    .filter(|&v| !seen[v])
                    .collect();
                if free.is_empty() {
                    break;
                }
                let v = free[next(free.len())];
                seen[v] = true;
                r.push(v);
            }
            let (t, w) = ctx.time_weight(&r);
            let state = (t, w, ctx.cost_of(t, w));
            let mut scan = None;
            'scan: for i in 1..r.len().saturating_sub(1) {
                for j in i + 1..r.len() - 1 {
                    if let Some(new) = ctx.two_opt_gain(&r, i, j, state, ctx.budget) {
                        scan = Some((i, j, new));
                        break 'scan;
                    }
                }
            }
            found += usize::from(scan.is_some());
            assert_eq!(
                ctx.two_opt_full(&r, &mut pos, state, ctx.budget),
                scan,
                "{r:?}"
            );
        }
        assert!(found >= 50, "only {found} walks with an improving move");
    }

    /// A complete graph of 24 waypoints whose edge lengths are their distances stretched by
    /// U(0.7, 1.5) (so the triangle inequality fails by up to ~800 m), node tasks with values and
    /// durations, budget 4000 s at 1 m/s.
    fn stretched(seed: u64) -> Network {
        use armsp_metaheur::population::uniform;
        let mut rng = armsp_metaheur::rng::seeded(seed);
        let n = 24;
        let pts: Vec<(f64, f64)> = (0..n)
            .map(|_| {
                (
                    uniform(&mut rng, 0.0, 1000.0),
                    uniform(&mut rng, 0.0, 1000.0),
                )
            })
            .collect();
        let nodes: Vec<String> = (0..n)
            .map(|i| {
                format!(
                    r#"{{"id": {i}, "x": {:.3}, "y": {:.3}, "task": {{"value": {:.0}, "duration_s": {:.0}}}}}"#,
                    pts[i].0,
                    pts[i].1,
                    uniform(&mut rng, 1.0, 10.0),
                    uniform(&mut rng, 0.0, 30.0)
                )
            })
            .collect();
        let mut edges = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let d = ((pts[i].0 - pts[j].0).powi(2) + (pts[i].1 - pts[j].1).powi(2)).sqrt();
                let d = (d * uniform(&mut rng, 0.7, 1.5)).max(1.0);
                edges.push(format!(
                    r#"{{"from": {i}, "to": {j}, "distance_m": {d:.3}}}"#
                ));
            }
        }
        let json = format!(
            r#"{{"speed_mps": 1, "budget_s": 4000, "start": 0, "destination": 1, "untasked_edge_weight": 0, "nodes": [{}], "edges": [{}]}}"#,
            nodes.join(","),
            edges.join(",")
        );
        let file: NetworkFile = serde_json::from_str(&json).unwrap();
        Network::from_file(&file).unwrap()
    }

    /// On dense networks the full pass skips the insertions and swaps whose added time the
    /// triangle bound rules out: on complete graphs that break the triangle inequality, every
    /// route improves to what the unbounded scan gives (the bound switched off by an infinite
    /// slack), for both objectives — and the bound does rule out moves on them.
    #[test]
    fn the_bounded_full_pass_improves_as_the_whole_scan_does() {
        let mut rng = armsp_metaheur::rng::seeded(11);
        let mut bounded_places = 0;
        for seed in 0..4 {
            let net = stretched(seed);
            for kind in [
                crate::ObjectiveKind::MaxWeight,
                crate::ObjectiveKind::Thesis,
            ] {
                let objective = Objective {
                    kind,
                    ..Objective::default()
                };
                let ctx = TarContext::new(&net, objective, Decoder::BudgetAware, true);
                assert!(
                    ctx.dense && ctx.triangle_slack > 100.0,
                    "{}",
                    ctx.triangle_slack
                );
                let mut open = TarContext::new(&net, objective, Decoder::BudgetAware, true);
                open.triangle_slack = f64::INFINITY;
                for _ in 0..40 {
                    // A random simple path 0 → … → 1 within the budget.
                    let mut r = vec![0];
                    let len = 1 + armsp_metaheur::population::index(&mut rng, 12);
                    while r.len() < len {
                        let v = 2 + armsp_metaheur::population::index(&mut rng, ctx.n - 2);
                        if !r.contains(&v) {
                            r.push(v);
                        }
                    }
                    r.push(1);
                    let (t, _) = ctx.time_weight(&r);
                    if t > ctx.budget {
                        continue;
                    }
                    for p in r.windows(2) {
                        let o = ctx.edge(p[0], p[1]).unwrap();
                        let reach = ctx.reach(ctx.budget - t + 2.0 * ctx.edge_time[o]);
                        let longest = ctx.by_time[p[0]].last().map_or(0.0, |x| ctx.edge_time[x.1]);
                        bounded_places += usize::from(reach < longest);
                    }
                    assert_eq!(
                        ctx.improve_route(r.clone()),
                        open.improve_route(r.clone()),
                        "{r:?}"
                    );
                }
            }
        }
        assert!(
            bounded_places > 100,
            "the bound ruled out moves at {bounded_places} places"
        );
    }
}
