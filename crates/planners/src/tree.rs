//! The search tree: nodes (state, accumulated cost, control, parent) in insertion order.
//!
//! A parent always precedes its children, so indices double as a topological order and a
//! path is recovered by walking parent links back to the root.

use nalgebra::SVector;

/// Parent index of the root.
pub const NO_PARENT: u32 = u32::MAX;

/// One tree node: the augmented state z = (x, s) and how it was reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node<const NX: usize, const NU: usize> {
    /// System state x.
    pub x: SVector<f64, NX>,
    /// Accumulated cost s from the root.
    pub cost: f64,
    /// Control held over the step from the parent (zero for the root).
    pub control: SVector<f64, NU>,
    /// Index of the parent; [`NO_PARENT`] for the root (see [`Node::parent`]).
    pub parent: u32,
    /// Steps from the root.
    pub depth: u32,
}

impl<const NX: usize, const NU: usize> Node<NX, NU> {
    /// The parent's index, `None` for the root.
    #[inline]
    pub fn parent(&self) -> Option<usize> {
        (self.parent != NO_PARENT).then_some(self.parent as usize)
    }

    /// Whether this is the root.
    #[inline]
    pub fn is_root(&self) -> bool {
        self.parent == NO_PARENT
    }
}

/// A tree of [`Node`]s grown from one root; every parent index points to an earlier node.
#[derive(Debug, Clone, PartialEq)]
pub struct Tree<const NX: usize, const NU: usize> {
    nodes: Vec<Node<NX, NU>>,
}

impl<const NX: usize, const NU: usize> Tree<NX, NU> {
    /// A tree holding only the root (x0, s = 0), with room for `capacity` nodes in total.
    pub fn with_root(x0: SVector<f64, NX>, capacity: usize) -> Self {
        let mut nodes = Vec::with_capacity(capacity.max(1));
        nodes.push(Node {
            x: x0,
            cost: 0.0,
            control: SVector::zeros(),
            parent: NO_PARENT,
            depth: 0,
        });
        Self { nodes }
    }

    /// Append a child of `parent` and return its index.
    ///
    /// # Panics
    /// If `parent` is not an index of this tree, or the tree would exceed `u32::MAX - 1` nodes.
    #[inline]
    pub fn add_child(
        &mut self,
        parent: usize,
        x: SVector<f64, NX>,
        cost: f64,
        control: SVector<f64, NU>,
    ) -> usize {
        let depth = self.nodes[parent].depth + 1;
        let index = self.nodes.len();
        assert!(index < NO_PARENT as usize, "tree is full (u32 indices)");
        self.nodes.push(Node {
            x,
            cost,
            control,
            parent: parent as u32,
            depth,
        });
        index
    }

    /// Number of nodes (at least 1: the root).
    #[inline]
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false: a tree has its root.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// All nodes in insertion order (index 0 is the root).
    #[inline]
    pub fn nodes(&self) -> &[Node<NX, NU>] {
        &self.nodes
    }

    /// Node `i`.
    ///
    /// # Panics
    /// If `i >= self.len()`.
    #[inline]
    pub fn node(&self, i: usize) -> &Node<NX, NU> {
        &self.nodes[i]
    }

    /// The root.
    #[inline]
    pub fn root(&self) -> &Node<NX, NU> {
        &self.nodes[0]
    }

    /// Node indices from the root to `i`, both included.
    ///
    /// # Panics
    /// If `i >= self.len()`.
    pub fn path_to(&self, i: usize) -> Vec<usize> {
        let mut path = Vec::with_capacity(self.nodes[i].depth as usize + 1);
        let mut k = Some(i);
        while let Some(j) = k {
            path.push(j);
            k = self.nodes[j].parent();
        }
        path.reverse();
        path
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector1, Vector2};

    #[test]
    fn path_walks_parents_back_to_the_root() {
        let mut t = Tree::<2, 1>::with_root(Vector2::zeros(), 4);
        let a = t.add_child(0, Vector2::new(1.0, 0.0), 0.5, Vector1::new(1.0));
        let b = t.add_child(0, Vector2::new(2.0, 0.0), 0.5, Vector1::new(1.0));
        let c = t.add_child(a, Vector2::new(3.0, 0.0), 1.0, Vector1::new(1.0));
        assert_eq!(t.path_to(c), vec![0, a, c]);
        assert_eq!(t.path_to(b), vec![0, b]);
        assert_eq!(t.path_to(0), vec![0]);
        assert_eq!(t.node(c).depth, 2);
        assert_eq!(t.node(c).parent(), Some(a));
        assert!(t.root().is_root() && t.root().parent().is_none());
    }
}
