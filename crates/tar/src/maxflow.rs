//! Maximum flow (Dinic) on small undirected graphs, for the subtour-cut separation of the
//! exact reference.

use std::collections::VecDeque;

/// A flow network with undirected capacities.
pub struct FlowGraph {
    n: usize,
    head: Vec<Vec<usize>>,
    to: Vec<usize>,
    cap: Vec<f64>,
}

impl FlowGraph {
    /// An empty graph on `n` nodes.
    pub fn new(n: usize) -> Self {
        FlowGraph {
            n,
            head: vec![Vec::new(); n],
            to: Vec::new(),
            cap: Vec::new(),
        }
    }

    /// Adds an undirected edge of capacity `c` (two arcs, each the other's residual).
    pub fn add_undirected(&mut self, a: usize, b: usize, c: f64) {
        let i = self.to.len();
        self.to.push(b);
        self.cap.push(c);
        self.head[a].push(i);
        self.to.push(a);
        self.cap.push(c);
        self.head[b].push(i + 1);
    }

    /// Maximum flow from `s` to `t` and the nodes on `t`'s side of a minimum cut. The graph's
    /// capacities are consumed (build a fresh graph per query).
    pub fn min_cut(&mut self, s: usize, t: usize) -> (f64, Vec<bool>) {
        let mut flow = 0.0;
        let eps = 1e-12;
        loop {
            // BFS levels on the residual graph.
            let mut level = vec![usize::MAX; self.n];
            level[s] = 0;
            let mut q = VecDeque::from([s]);
            while let Some(u) = q.pop_front() {
                for &i in &self.head[u] {
                    let v = self.to[i];
                    if self.cap[i] > eps && level[v] == usize::MAX {
                        level[v] = level[u] + 1;
                        q.push_back(v);
                    }
                }
            }
            if level[t] == usize::MAX {
                let source_side: Vec<bool> = level.iter().map(|l| *l != usize::MAX).collect();
                return (flow, source_side.iter().map(|x| !x).collect());
            }
            let mut it = vec![0usize; self.n];
            loop {
                let f = self.augment(s, t, f64::INFINITY, &level, &mut it);
                if f <= eps {
                    break;
                }
                flow += f;
            }
        }
    }

    fn augment(
        &mut self,
        u: usize,
        t: usize,
        pushed: f64,
        level: &[usize],
        it: &mut [usize],
    ) -> f64 {
        if u == t {
            return pushed;
        }
        while it[u] < self.head[u].len() {
            let i = self.head[u][it[u]];
            let v = self.to[i];
            if self.cap[i] > 1e-12 && level[v] == level[u].wrapping_add(1) {
                let f = self.augment(v, t, pushed.min(self.cap[i]), level, it);
                if f > 1e-12 {
                    self.cap[i] -= f;
                    self.cap[i ^ 1] += f;
                    return f;
                }
            }
            it[u] += 1;
        }
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_cut() {
        // 0 –2– 1 –1– 2, 0 –1– 2: max flow 0→2 is 2; cut separates {2}.
        let mut g = FlowGraph::new(3);
        g.add_undirected(0, 1, 2.0);
        g.add_undirected(1, 2, 1.0);
        g.add_undirected(0, 2, 1.0);
        let (f, sink) = g.min_cut(0, 2);
        assert!((f - 2.0).abs() < 1e-12);
        assert_eq!(sink, vec![false, false, true]);
        let mut g = FlowGraph::new(3);
        g.add_undirected(0, 1, 1.0);
        let (f, sink) = g.min_cut(0, 2);
        assert_eq!(f, 0.0);
        assert!(sink[2] && !sink[0] && !sink[1]);
    }
}
