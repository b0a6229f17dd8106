//! Body numbering and lower body arrays (Huston 10.8, 11.1, 11.2; Section 6.2 of the book).
//!
//! Bodies keep Huston's numbers: the inertial frame R is 0 and the bodies are 1..=N, numbered so
//! that every body K has exactly one adjoining lower-numbered body L(K) < K. The lower body
//! array L(K) is the whole description of the tree; the higher-order arrays are
//! L^p(K) = L(L^(p-1)(K)), continued until every entry is 0 (Tables 10.2, 10.3, 11.3, 11.4).
//!
//! This module is the one place where Huston's numbers meet 0-based indices: a body's index is
//! `number - 1`.

use thiserror::Error;

/// Why a lower body array does not describe a tree numbered by Huston's rule.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum TopologyError {
    /// The array is empty.
    #[error("the model has no bodies")]
    Empty,
    /// L(K) names a body that does not exist.
    #[error("body {body}: its lower body {lower} does not exist (the bodies are 1..={count}, and 0 is the inertial frame R)")]
    UnknownLower {
        /// The body K.
        body: usize,
        /// Its lower body L(K).
        lower: usize,
        /// The number of bodies N.
        count: usize,
    },
    /// L(K) = K.
    #[error("body {body} is its own lower body (rule: L(K) < K)")]
    SelfLoop {
        /// The body K.
        body: usize,
    },
    /// Following L from K comes back to K.
    #[error("bodies {} form a cycle (rule: L(K) < K, so every chain of lower bodies ends at R)", fmt_cycle(.cycle))]
    Cycle {
        /// The bodies of the cycle, in the order L leads through them.
        cycle: Vec<usize>,
    },
    /// L(K) > K but without a cycle: the tree is valid but not numbered by Huston's rule.
    #[error("body {body}: its lower body {lower} is not lower-numbered (rule: L(K) < K; renumber the bodies outward from body 1)")]
    NotLowerNumbered {
        /// The body K.
        body: usize,
        /// Its lower body L(K) > K.
        lower: usize,
    },
    /// Body 1 must be the reference body, attached to R.
    #[error("body 1 must have the inertial frame R (0) as its lower body, not {lower}")]
    FirstNotRoot {
        /// Body 1's lower body as given.
        lower: usize,
    },
}

fn fmt_cycle(c: &[usize]) -> String {
    c.iter()
        .map(|b| b.to_string())
        .collect::<Vec<_>>()
        .join(" -> ")
}

/// An open tree of bodies, from its lower body array.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topology {
    /// `lower[k - 1] = L(K)`.
    lower: Vec<usize>,
    /// `children[k]` for k = 0 (R) ..= N: the bodies whose lower body is k, ascending.
    children: Vec<Vec<usize>>,
}

impl Topology {
    /// Build from `L(1), L(2), ..., L(N)`. Checks the numbering rule: every entry is 0..K-1
    /// for body K, and body 1 is attached to R.
    pub fn from_lower_body_array(lower: &[usize]) -> Result<Topology, TopologyError> {
        let n = lower.len();
        if n == 0 {
            return Err(TopologyError::Empty);
        }
        for (i, &l) in lower.iter().enumerate() {
            let k = i + 1;
            if l > n {
                return Err(TopologyError::UnknownLower {
                    body: k,
                    lower: l,
                    count: n,
                });
            }
        }
        for (i, &l) in lower.iter().enumerate() {
            let k = i + 1;
            if l == k {
                return Err(TopologyError::SelfLoop { body: k });
            }
            if l > k {
                // Either a cycle or a tree numbered the wrong way: tell which.
                let mut seen = vec![k];
                let mut b = l;
                while b != 0 && seen.len() <= n {
                    if b == k {
                        seen.push(k);
                        return Err(TopologyError::Cycle { cycle: seen });
                    }
                    if seen.contains(&b) {
                        break;
                    }
                    seen.push(b);
                    b = lower[b - 1];
                }
                return Err(TopologyError::NotLowerNumbered { body: k, lower: l });
            }
        }
        if lower[0] != 0 {
            return Err(TopologyError::FirstNotRoot { lower: lower[0] });
        }
        let mut children = vec![Vec::new(); n + 1];
        for (i, &l) in lower.iter().enumerate() {
            children[l].push(i + 1);
        }
        Ok(Topology {
            lower: lower.to_vec(),
            children,
        })
    }

    /// Number of bodies N.
    pub fn len(&self) -> usize {
        self.lower.len()
    }

    /// Always false: a topology has at least one body.
    pub fn is_empty(&self) -> bool {
        self.lower.is_empty()
    }

    /// The lower body array `L(1..=N)`.
    pub fn lower_body_array(&self) -> &[usize] {
        &self.lower
    }

    /// L(K) for body number `k` (1..=N); L(0) = 0 by convention.
    pub fn lower(&self, k: usize) -> usize {
        if k == 0 {
            0
        } else {
            self.lower[k - 1]
        }
    }

    /// The higher-order lower body number L^p(K), with L^0(K) = K (Huston Section 6.2).
    pub fn lower_p(&self, k: usize, p: usize) -> usize {
        let mut b = k;
        for _ in 0..p {
            if b == 0 {
                return 0;
            }
            b = self.lower(b);
        }
        b
    }

    /// The rows L^1, L^2, ... of Tables 10.2, 10.3, 11.3 and 11.4, each of length N, continued
    /// until a row is all zeros (that last row included, as in the book).
    pub fn higher_order_arrays(&self) -> Vec<Vec<usize>> {
        let mut rows = Vec::new();
        let mut row = self.lower.clone();
        loop {
            let done = row.iter().all(|&b| b == 0);
            rows.push(row.clone());
            if done {
                return rows;
            }
            row = row.iter().map(|&b| self.lower(b)).collect();
        }
    }

    /// The chain from body K down to R, excluding R: `[K, L(K), L^2(K), ..., 1]`.
    /// (The bodies whose ξ vectors sum to the position of Gk, Huston 10.87, 10.88.)
    pub fn chain_to_root(&self, k: usize) -> Vec<usize> {
        let mut out = Vec::new();
        let mut b = k;
        while b != 0 {
            out.push(b);
            b = self.lower(b);
        }
        out
    }

    /// The path from the root body to K: `[1, ..., L(K), K]`.
    pub fn path_from_root(&self, k: usize) -> Vec<usize> {
        let mut c = self.chain_to_root(k);
        c.reverse();
        c
    }

    /// The depth of body K: the number of bodies in its chain to R (body 1 has depth 1).
    pub fn depth(&self, k: usize) -> usize {
        self.chain_to_root(k).len()
    }

    /// The bodies whose lower body is `k` (0 for R), ascending.
    pub fn children(&self, k: usize) -> &[usize] {
        &self.children[k]
    }

    /// Body K and every body outboard of it, ascending.
    pub fn subtree(&self, k: usize) -> Vec<usize> {
        let mut out = vec![k];
        let mut i = 0;
        while i < out.len() {
            out.extend_from_slice(&self.children[out[i]]);
            i += 1;
        }
        out.sort_unstable();
        out
    }

    /// True when `a` is on the chain from `b` to R (a body is its own ancestor).
    pub fn is_ancestor(&self, a: usize, b: usize) -> bool {
        let mut x = b;
        while x != 0 {
            if x == a {
                return true;
            }
            x = self.lower(x);
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 10.1: the 12-body system of Figure 10.13.
    const L_10_1: [usize; 12] = [0, 1, 2, 1, 4, 5, 6, 5, 8, 1, 10, 2];
    /// Equation 11.2 / Table 11.3: the 10-body generic system of Figure 11.2.
    const L_11_2: [usize; 10] = [0, 1, 2, 2, 4, 5, 4, 7, 7, 1];
    /// Table 10.3 / 11.4: the 17-body human model.
    const L_HUMAN: [usize; 17] = [0, 1, 2, 3, 4, 5, 3, 7, 3, 9, 10, 1, 12, 13, 1, 15, 16];

    #[test]
    fn table_10_2() {
        // Table 10.2 is garbled in the extraction: the cells of columns 10 to 12 are shifted one
        // row up ("L(K) 0 1 2 1 4 5 6 5 8 1 10 2 | 0 1 1", "L2(K) 0 0 1 0 1 4 5 4 5 | 0 0 0").
        // Reassembled by column, and by applying L repeatedly, the table is:
        let t = Topology::from_lower_body_array(&L_10_1).unwrap();
        let rows = t.higher_order_arrays();
        assert_eq!(
            rows,
            vec![
                L_10_1.to_vec(),
                vec![0, 0, 1, 0, 1, 4, 5, 4, 5, 0, 1, 1],
                vec![0, 0, 0, 0, 0, 1, 4, 1, 4, 0, 0, 0],
                vec![0, 0, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0],
                vec![0; 12],
            ]
        );
    }

    #[test]
    fn table_11_3() {
        let t = Topology::from_lower_body_array(&L_11_2).unwrap();
        assert_eq!(
            t.higher_order_arrays(),
            vec![
                L_11_2.to_vec(),
                vec![0, 0, 1, 1, 2, 4, 2, 4, 4, 0],
                vec![0, 0, 0, 0, 1, 2, 1, 2, 2, 0],
                vec![0, 0, 0, 0, 0, 1, 0, 1, 1, 0],
                vec![0; 10],
            ]
        );
    }

    #[test]
    fn tables_10_3_and_11_4() {
        // Printed identically in Tables 10.3 and 11.4.
        let t = Topology::from_lower_body_array(&L_HUMAN).unwrap();
        assert_eq!(
            t.higher_order_arrays(),
            vec![
                L_HUMAN.to_vec(),
                vec![0, 0, 1, 2, 3, 4, 2, 3, 2, 3, 9, 0, 1, 12, 0, 1, 15],
                vec![0, 0, 0, 1, 2, 3, 1, 2, 1, 2, 3, 0, 0, 1, 0, 0, 1],
                vec![0, 0, 0, 0, 1, 2, 0, 1, 0, 1, 2, 0, 0, 0, 0, 0, 0],
                vec![0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0],
                vec![0; 17],
            ]
        );
    }

    #[test]
    fn chains_of_10_87_and_10_88() {
        // Huston (10.87): p9 = ξ1 + ξ4 + ξ5 + ξ8 + ξ9 + r9 in the 12-body system.
        let t = Topology::from_lower_body_array(&L_10_1).unwrap();
        assert_eq!(t.path_from_root(9), vec![1, 4, 5, 8, 9]);
        // Huston (10.88), the human model. The printed p7 reads ξ1 + ξ2 + ξ5 + ξ7 + r7; the neck
        // hangs on the chest (L(7) = 3, Table 10.3), so ξ5 is a misprint for ξ3.
        let h = Topology::from_lower_body_array(&L_HUMAN).unwrap();
        let expected: [&[usize]; 17] = [
            &[1],
            &[1, 2],
            &[1, 2, 3],
            &[1, 2, 3, 4],
            &[1, 2, 3, 4, 5],
            &[1, 2, 3, 4, 5, 6],
            &[1, 2, 3, 7],
            &[1, 2, 3, 7, 8],
            &[1, 2, 3, 9],
            &[1, 2, 3, 9, 10],
            &[1, 2, 3, 9, 10, 11],
            &[1, 12],
            &[1, 12, 13],
            &[1, 12, 13, 14],
            &[1, 15],
            &[1, 15, 16],
            &[1, 15, 16, 17],
        ];
        for (i, e) in expected.iter().enumerate() {
            assert_eq!(h.path_from_root(i + 1), e.to_vec(), "body {}", i + 1);
        }
        assert_eq!(h.chain_to_root(6), vec![6, 5, 4, 3, 2, 1]);
        assert_eq!(h.depth(11), 6);
    }

    #[test]
    fn children_and_subtrees() {
        let h = Topology::from_lower_body_array(&L_HUMAN).unwrap();
        assert_eq!(h.children(0), &[1]);
        assert_eq!(h.children(1), &[2, 12, 15]);
        assert_eq!(h.children(3), &[4, 7, 9]);
        assert_eq!(h.subtree(3), vec![3, 4, 5, 6, 7, 8, 9, 10, 11]);
        assert_eq!(h.subtree(12), vec![12, 13, 14]);
        assert!(h.is_ancestor(1, 17));
        assert!(!h.is_ancestor(12, 17));
        assert_eq!(h.lower_p(6, 4), 2);
        assert_eq!(h.lower_p(6, 9), 0);
    }

    #[test]
    fn numbering_errors_name_the_body() {
        assert_eq!(
            Topology::from_lower_body_array(&[]),
            Err(TopologyError::Empty)
        );
        assert_eq!(
            Topology::from_lower_body_array(&[0, 1, 7]),
            Err(TopologyError::UnknownLower {
                body: 3,
                lower: 7,
                count: 3
            })
        );
        assert_eq!(
            Topology::from_lower_body_array(&[0, 2]),
            Err(TopologyError::SelfLoop { body: 2 })
        );
        assert_eq!(
            Topology::from_lower_body_array(&[0, 3, 2]),
            Err(TopologyError::Cycle {
                cycle: vec![2, 3, 2]
            })
        );
        assert_eq!(
            Topology::from_lower_body_array(&[0, 3, 1]),
            Err(TopologyError::NotLowerNumbered { body: 2, lower: 3 })
        );
        let e = Topology::from_lower_body_array(&[0, 3, 2]).unwrap_err();
        assert!(e.to_string().contains("2 -> 3 -> 2"), "{e}");
    }
}
