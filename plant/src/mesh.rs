//! The finite-element mesh: node numbering and the element table (struct of arrays).
//!
//! Node 0 is the hub. Main tether i (0-based) owns nodes `1 + i·n_m .. 1 + (i+1)·n_m`, the
//! last of them its remote unit. Auxiliary tether i runs from remote unit i to remote unit
//! i+1 (mod N) through its n_a − 1 interior nodes, numbered after all main tether nodes.
//! Main tether elements come first (element `i·n_m + j` is element j of tether i, j = 0 at
//! the hub), then the auxiliary ones.

use crate::config::{SailConfig, axial_stiffness_n};

/// Node numbering and the element table of a sail.
#[derive(Debug, Clone)]
pub struct Mesh {
    /// Number of main tethers N.
    pub n_main: usize,
    /// Elements per main tether n_m.
    pub per_main: usize,
    /// Elements per auxiliary tether n_a (0 when there are no auxiliary tethers).
    pub per_aux: usize,
    /// Total node count (hub included).
    pub n_nodes: usize,
    /// First node of element k.
    pub node_a: Vec<u32>,
    /// Second node of element k.
    pub node_b: Vec<u32>,
    /// Undeformed length of element k, m.
    pub rest_length_m: Vec<f64>,
    /// Axial stiffness E·A of element k, N.
    pub axial_stiffness_n: Vec<f64>,
    /// Kelvin–Voigt damping time of element k, s.
    pub kelvin_voigt_s: Vec<f64>,
    /// Linear density of element k, kg/m.
    pub linear_density_kg_m: Vec<f64>,
    /// Lumped point mass at each node, kg (hub and remote units; 0 elsewhere).
    pub point_mass_kg: Vec<f64>,
    /// Root element (the one at the hub) of each main tether: element 0 of the tether, or
    /// while a tether is being deployed its innermost active element (docs/deployment.md).
    pub main_root: Vec<usize>,
    /// Elements still on the reels during a deployment (zero stiffness and mass; not counted
    /// as slack); 0 for fixed-length tethers.
    pub stowed_elements: usize,
}

impl Mesh {
    /// Build the mesh of a (checked) config.
    pub fn new(cfg: &SailConfig) -> Mesh {
        let n_main = cfg.mesh.main_tethers;
        let per_main = cfg.mesh.elements_per_main_tether;
        let per_aux = if cfg.mesh.aux_tethers {
            cfg.mesh.elements_per_aux_tether
        } else {
            0
        };
        let n_nodes = 1 + n_main * per_main + n_main * per_aux.saturating_sub(1);
        let mut mesh = Mesh {
            n_main,
            per_main,
            per_aux,
            n_nodes,
            node_a: Vec::new(),
            node_b: Vec::new(),
            rest_length_m: Vec::new(),
            axial_stiffness_n: Vec::new(),
            kelvin_voigt_s: Vec::new(),
            linear_density_kg_m: Vec::new(),
            point_mass_kg: vec![0.0; n_nodes],
            main_root: (0..n_main).map(|t| t * per_main).collect(),
            stowed_elements: 0,
        };
        let main = &cfg.main_tether;
        let main_ea = axial_stiffness_n(main.youngs_modulus_pa, main.radius_m);
        for i in 0..n_main {
            for j in 0..per_main {
                let a = if j == 0 { 0 } else { mesh.main_node(i, j - 1) };
                let b = mesh.main_node(i, j);
                mesh.push(a, b, main.length_m / per_main as f64, main_ea);
                mesh.linear_density_kg_m.push(main.linear_density_kg_m);
                mesh.kelvin_voigt_s.push(main.kelvin_voigt_s);
            }
        }
        if per_aux > 0 {
            let aux = &cfg.aux_tether;
            let aux_ea = axial_stiffness_n(aux.youngs_modulus_pa, aux.radius_m);
            let len = cfg.aux_length_m() / per_aux as f64;
            for i in 0..n_main {
                for j in 0..per_aux {
                    let a = mesh.aux_path_node(i, j);
                    let b = mesh.aux_path_node(i, j + 1);
                    mesh.push(a, b, len, aux_ea);
                    mesh.linear_density_kg_m.push(aux.linear_density_kg_m);
                    mesh.kelvin_voigt_s.push(aux.kelvin_voigt_s);
                }
            }
        }
        mesh.point_mass_kg[0] = cfg.masses.hub_kg;
        for i in 0..n_main {
            let ru = mesh.remote_unit(i);
            mesh.point_mass_kg[ru] = cfg.masses.remote_unit_kg;
        }
        mesh
    }

    fn push(&mut self, a: usize, b: usize, rest_length_m: f64, axial_stiffness_n: f64) {
        self.node_a.push(a as u32);
        self.node_b.push(b as u32);
        self.rest_length_m.push(rest_length_m);
        self.axial_stiffness_n.push(axial_stiffness_n);
    }

    /// Number of elements.
    pub fn n_elements(&self) -> usize {
        self.node_a.len()
    }

    /// Number of main tether elements (they come first).
    pub fn n_main_elements(&self) -> usize {
        self.n_main * self.per_main
    }

    /// Node j (0-based, j = n_m − 1 is the remote unit) of main tether i.
    pub fn main_node(&self, tether: usize, j: usize) -> usize {
        1 + tether * self.per_main + j
    }

    /// Remote unit node of main tether i.
    pub fn remote_unit(&self, tether: usize) -> usize {
        self.main_node(tether, self.per_main - 1)
    }

    /// Interior node j (0-based) of auxiliary tether i.
    pub fn aux_node(&self, tether: usize, j: usize) -> usize {
        1 + self.n_main * self.per_main + tether * (self.per_aux - 1) + j
    }

    /// Node k (0 = remote unit i, n_a = remote unit i+1) along auxiliary tether i.
    pub fn aux_path_node(&self, tether: usize, k: usize) -> usize {
        if k == 0 {
            self.remote_unit(tether)
        } else if k == self.per_aux {
            self.remote_unit((tether + 1) % self.n_main)
        } else {
            self.aux_node(tether, k - 1)
        }
    }

    /// Element index of element j (0 at the hub) of main tether i.
    pub fn main_element(&self, tether: usize, j: usize) -> usize {
        tether * self.per_main + j
    }

    /// Root element (at the hub) of main tether i.
    pub fn root_element(&self, tether: usize) -> usize {
        self.main_root[tether]
    }

    /// Element index of element j of auxiliary tether i.
    pub fn aux_element(&self, tether: usize, j: usize) -> usize {
        self.n_main_elements() + tether * self.per_aux + j
    }

    /// Some element attached to a node (for error reports).
    pub fn element_at_node(&self, node: usize) -> usize {
        (0..self.n_elements())
            .find(|&k| self.node_a[k] as usize == node || self.node_b[k] as usize == node)
            .unwrap_or(0)
    }
}
