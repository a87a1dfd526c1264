//! An Euler–Bernoulli beam with piezoelectric patch actuators, by finite elements.
//!
//! Nodes 0 … E sit at xₑ = e·L/E; each carries a transverse displacement w (m)
//! and a rotation θ = ∂w/∂x (rad), ordered node by node: global DOF 2e is wₑ,
//! 2e+1 is θₑ (2(E+1) in all). Element e (1 … E) joins nodes e−1 and e with
//! Hermite cubic shape functions, length h = L/E, I = b t³/12, A = b t:
//!
//! ```text
//!   Kₑ = EI/h³ ·[[ 12,   6h, −12,   6h],      Mₑ = ρAh/420 ·[[156,   22h,  54,  −13h],
//!                [ 6h,  4h², −6h,  2h²],                    [22h,   4h²,  13h, −3h²],
//!                [−12, −6h,   12, −6h],                     [ 54,   13h, 156,  −22h],
//!                [ 6h,  2h², −6h,  4h²]]                    [−13h, −3h², −22h,  4h²]]
//! ```
//!
//! (the consistent mass). A pinned end removes its w, a clamped end its w and
//! θ; the model lives on the remaining free DOFs, in global order.
//!
//! **Actuators** (pin-force model): location e is a patch bonded over element
//! e. At voltage V it applies the couple Ka·V, Ka = E_p·d31·b_p·(t_b + t_p)/2
//! (N·m/V), as the nodal loads −Ka on θₑ₋₁ and +Ka on θₑ; a rotation removed
//! by a clamp drops its entry. The input u is the voltage (V). The patch's own
//! mass and stiffness are neglected: the model is the bare beam's, which is
//! accurate while t_p·E_p ≪ t_b·E_b and the patches are few.

use std::fmt;
use std::str::FromStr;

use faer::Mat;

use crate::modal::check_modes;
use crate::model::{
    check_mode_count, project, static_solve, BeamLayout, BuiltModel, Model, ModelKind, PointLoad,
};
use crate::rigid::{self, RigidBodyModes, RigidBodySummary};
use crate::{reduce, refine, ModalDamping, ModalModel, PlantError, Result};

/// Most elements a beam may have: the dense eigensolver on 2(E+1) DOFs stays
/// within seconds and a few hundred MB.
pub const MAX_ELEMENTS: usize = 2000;

/// The accepted `supports` values, and why the others are refused.
const ACCEPTED_SUPPORTS: &str = "clamped-free, free-clamped, pinned-pinned, clamped-clamped, \
    clamped-pinned, pinned-clamped, free-free, pinned-free, free-pinned (the last three have \
    rigid-body modes, excluded from the controlled model by default: `rigid_body_modes`)";

/// How one end of the beam is held.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Support {
    /// w = 0 and θ = 0.
    Clamped,
    /// w = 0, θ free.
    Pinned,
    /// Nothing held.
    Free,
}

impl Support {
    /// The word used in the config (`"clamped"`, `"pinned"`, `"free"`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Clamped => "clamped",
            Self::Pinned => "pinned",
            Self::Free => "free",
        }
    }

    /// Whether this end holds w.
    fn holds_w(self) -> bool {
        self != Self::Free
    }

    /// Whether this end holds θ.
    fn holds_theta(self) -> bool {
        self == Self::Clamped
    }
}

impl fmt::Display for Support {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The supports of both ends: `left` at x = 0, `right` at x = L.
///
/// Parsed from and displayed as `"<left>-<right>"`, e.g. `"clamped-free"`.
/// Every pair of `clamped`, `pinned`, `free` is accepted. Free-free (two)
/// and pinned-free (one, either way) leave rigid-body modes, which a patch
/// couple cannot control: by default they are excluded from the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Supports {
    /// The end at x = 0.
    pub left: Support,
    /// The end at x = L.
    pub right: Support,
}

impl Supports {
    /// Whether this pair is one of the accepted ones: every pair (free-free
    /// and pinned-free have rigid-body modes, see `rigid_body_modes`).
    pub fn is_accepted(self) -> bool {
        true
    }

    fn refused(given: String) -> PlantError {
        PlantError::Choice {
            field: "supports",
            given,
            accepted: ACCEPTED_SUPPORTS,
        }
    }
}

impl fmt::Display for Supports {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}-{}", self.left, self.right)
    }
}

impl FromStr for Supports {
    type Err = PlantError;

    /// Parses `"<left>-<right>"` exactly (lower case); the error lists the
    /// accepted values.
    fn from_str(s: &str) -> Result<Self> {
        let word = |w: &str| match w {
            "clamped" => Some(Support::Clamped),
            "pinned" => Some(Support::Pinned),
            "free" => Some(Support::Free),
            _ => None,
        };
        let parsed = s.split_once('-').and_then(|(l, r)| {
            Some(Self {
                left: word(l)?,
                right: word(r)?,
            })
        });
        match parsed {
            Some(supports) if supports.is_accepted() => Ok(supports),
            _ => Err(Self::refused(s.to_owned())),
        }
    }
}

/// A piezoelectric patch, the same at every location.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Patch {
    /// Young's modulus E_p (Pa), > 0.
    pub youngs_modulus: f64,
    /// Piezoelectric strain constant d31 (m/V), nonzero, either sign (its sign
    /// is the poling direction: it flips the sign of every input column).
    pub d31: f64,
    /// Thickness t_p (m), > 0.
    pub thickness: f64,
    /// Width b_p (m), > 0; the config defaults it to the beam's width.
    pub width: f64,
}

/// A uniform Euler–Bernoulli beam with one candidate patch per element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beam {
    /// Length L (m), > 0.
    pub length: f64,
    /// Width b (m), > 0.
    pub width: f64,
    /// Thickness t_b (m), > 0 (bending is about the width axis: I = b t³/12).
    pub thickness: f64,
    /// Young's modulus E (Pa), > 0.
    pub youngs_modulus: f64,
    /// Density ρ (kg/m³), > 0.
    pub density: f64,
    /// How the ends are held.
    pub supports: Supports,
    /// Number of elements E (1 … [`MAX_ELEMENTS`]; at least 2 when both ends
    /// hold w, so that some node moves). Locations are the elements 1 … E.
    pub elements: usize,
    /// The patch actuator.
    pub patch: Patch,
}

/// A structural FE model on its free DOFs, with its candidate actuator loads.
#[derive(Debug, Clone, PartialEq)]
pub struct FeModel {
    /// Mass matrix on the free DOFs (n_free × n_free), symmetric positive definite.
    pub mass: Mat<f64>,
    /// Stiffness matrix on the free DOFs (n_free × n_free), symmetric.
    pub stiffness: Mat<f64>,
    /// n_free × L, column ℓ−1 the load pattern of location ℓ per unit input
    /// (L = E for beams; N·m/V on rotation DOFs).
    pub influence: Mat<f64>,
    /// Indices into the free DOFs of the transverse displacements the criteria
    /// use, in node order.
    pub displacement_dofs: Vec<usize>,
    /// Node number of each of those (beam: the nodes 0 … E that no support holds).
    pub displacement_nodes: Vec<usize>,
    /// x of nodes 0 … E (m).
    pub node_positions: Vec<f64>,
    /// Number of DOFs before the supports are applied (beam: 2(E+1)).
    pub total_dofs: usize,
}

impl Beam {
    /// Checks every field: each finite and > 0 (d31 finite and nonzero, any
    /// sign), 1 ≤ elements ≤ [`MAX_ELEMENTS`] (≥ 2 when both ends hold w),
    /// accepted supports. The error names the field as the config spells it.
    pub fn validate(&self) -> Result<()> {
        crate::error::check_positive(&[
            ("length", self.length),
            ("width", self.width),
            ("thickness", self.thickness),
            ("youngs_modulus", self.youngs_modulus),
            ("density", self.density),
            ("patch.youngs_modulus", self.patch.youngs_modulus),
            ("patch.thickness", self.patch.thickness),
            ("patch.width", self.patch.width),
        ])?;
        if !(self.patch.d31.is_finite() && self.patch.d31 != 0.0) {
            return Err(PlantError::Value {
                field: "patch.d31",
                rule: "must be finite and nonzero",
                value: self.patch.d31,
            });
        }
        if !self.supports.is_accepted() {
            return Err(Supports::refused(self.supports.to_string()));
        }
        if !(1..=MAX_ELEMENTS).contains(&self.elements) {
            return Err(PlantError::Value {
                field: "elements",
                rule: "must be between 1 and 2000",
                value: self.elements as f64,
            });
        }
        if self.elements < 2 && self.supports.left.holds_w() && self.supports.right.holds_w() {
            return Err(PlantError::Value {
                field: "elements",
                rule: "must be at least 2 when both ends are supported (else no node moves)",
                value: self.elements as f64,
            });
        }
        Ok(())
    }

    /// The patch couple per volt Ka = E_p·d31·b_p·(t_b + t_p)/2 (N·m/V).
    pub fn patch_constant(&self) -> f64 {
        let p = &self.patch;
        p.youngs_modulus * p.d31 * p.width * (self.thickness + p.thickness) / 2.0
    }

    /// The global DOF (2e for wₑ, 2e+1 for θₑ) of each free DOF, ascending:
    /// free DOF i is global DOF `free_dofs()[i]`.
    pub fn free_dofs(&self) -> Vec<usize> {
        let last = self.elements;
        (0..2 * (last + 1))
            .filter(|&g| {
                let (node, is_theta) = (g / 2, g % 2 == 1);
                let end = if node == 0 {
                    Some(self.supports.left)
                } else if node == last {
                    Some(self.supports.right)
                } else {
                    None
                };
                !end.is_some_and(|s| {
                    if is_theta {
                        s.holds_theta()
                    } else {
                        s.holds_w()
                    }
                })
            })
            .collect()
    }

    /// Assembles M, K and the actuator loads on the free DOFs (validates first).
    pub fn assemble(&self) -> Result<FeModel> {
        self.validate()?;
        let e_count = self.elements;
        let total_dofs = 2 * (e_count + 1);
        let free = self.free_dofs();
        let mut map = vec![None; total_dofs];
        for (i, &g) in free.iter().enumerate() {
            map[g] = Some(i);
        }
        let n = free.len();
        let h = self.length / e_count as f64;
        let area = self.width * self.thickness;
        let inertia = self.width * self.thickness.powi(3) / 12.0;
        let ke = element_matrix(
            self.youngs_modulus * inertia / h.powi(3),
            [
                [12.0, 6.0 * h, -12.0, 6.0 * h],
                [6.0 * h, 4.0 * h * h, -6.0 * h, 2.0 * h * h],
                [-12.0, -6.0 * h, 12.0, -6.0 * h],
                [6.0 * h, 2.0 * h * h, -6.0 * h, 4.0 * h * h],
            ],
        );
        let me = element_matrix(
            self.density * area * h / 420.0,
            [
                [156.0, 22.0 * h, 54.0, -13.0 * h],
                [22.0 * h, 4.0 * h * h, 13.0 * h, -3.0 * h * h],
                [54.0, 13.0 * h, 156.0, -22.0 * h],
                [-13.0 * h, -3.0 * h * h, -22.0 * h, 4.0 * h * h],
            ],
        );
        let mut stiffness = Mat::zeros(n, n);
        let mut mass = Mat::zeros(n, n);
        let mut influence = Mat::zeros(n, e_count);
        let ka = self.patch_constant();
        for e in 1..=e_count {
            // Element e: (w, θ) of node e−1, then of node e.
            let dofs = [2 * e - 2, 2 * e - 1, 2 * e, 2 * e + 1].map(|g| map[g]);
            for (a, da) in dofs.iter().enumerate() {
                for (b, db) in dofs.iter().enumerate() {
                    if let (Some(i), Some(j)) = (da, db) {
                        stiffness[(*i, *j)] += ke[a][b];
                        mass[(*i, *j)] += me[a][b];
                    }
                }
            }
            if let Some(i) = dofs[1] {
                influence[(i, e - 1)] = -ka;
            }
            if let Some(i) = dofs[3] {
                influence[(i, e - 1)] = ka;
            }
        }
        for (field, m) in [
            ("stiffness", &stiffness),
            ("mass", &mass),
            ("influence", &influence),
        ] {
            if !quell_linalg::is_finite(m.as_ref()) {
                return Err(PlantError::Matrix {
                    field,
                    rule: "overflows: the beam's parameters are beyond double range".into(),
                });
            }
        }
        let (displacement_dofs, displacement_nodes) = free
            .iter()
            .enumerate()
            .filter(|(_, &g)| g % 2 == 0)
            .map(|(i, &g)| (i, g / 2))
            .unzip();
        let node_positions = (0..=e_count)
            .map(|e| e as f64 * self.length / e_count as f64)
            .collect();
        Ok(FeModel {
            mass,
            stiffness,
            influence,
            displacement_dofs,
            displacement_nodes,
            node_positions,
            total_dofs,
        })
    }
}

/// c·base, entry by entry; symmetric `base` gives an exactly symmetric result.
fn element_matrix(c: f64, base: [[f64; 4]; 4]) -> [[f64; 4]; 4] {
    base.map(|row| row.map(|v| c * v))
}

impl Beam {
    /// Assembles the FE model, computes its `modes` + 2 lowest eigenpairs (all
    /// of them if fewer; dense, [`quell_linalg::eigh_generalized`]), sharpens
    /// them with [`crate::refine`] and reduces the model with [`crate::reduce`].
    /// The two extra pairs let the reduction see a degenerate cluster at the
    /// truncation.
    pub fn modal(&self, modes: usize, damping: &ModalDamping) -> Result<(FeModel, ModalModel)> {
        let (fe, modal, _) = self.modal_with(modes, damping, RigidBodyModes::Exclude)?;
        Ok((fe, modal))
    }

    /// [`Beam::modal`] with the rigid-body modes of a free-free or
    /// pinned-free beam (two, one) excluded or kept at frequency 0; also
    /// returns how many were found.
    pub fn modal_with(
        &self,
        modes: usize,
        damping: &ModalDamping,
        rigid_body_modes: RigidBodyModes,
    ) -> Result<(FeModel, ModalModel, usize)> {
        let fe = self.assemble()?;
        let n = fe.mass.nrows();
        check_modes(modes, n)?;
        let (k, m) = (fe.stiffness.as_ref(), fe.mass.as_ref());
        // Rigid motion is left unless both ends hold w or one is clamped.
        let (l, r) = (self.supports.left, self.supports.right);
        let held = (l.holds_w() && r.holds_w()) || l.holds_theta() || r.holds_theta();
        let free = !held;
        let extra = if free && rigid_body_modes == RigidBodyModes::Exclude {
            2
        } else {
            0
        };
        let first = quell_linalg::eigh_generalized(k, m, (modes + 2 + extra).min(n))?;
        let pairs = refine(k, m, &first, modes)?;
        let trace = |a: &Mat<f64>| (0..n).map(|i| a[(i, i)]).sum::<f64>();
        let scale = rigid::lambda_scale(trace(&fe.stiffness), trace(&fe.mass));
        let found = rigid::count(&pairs.values, scale);
        let pairs = rigid::treat(pairs, found, rigid_body_modes);
        check_modes(modes, pairs.len())?;
        let model = reduce(
            &pairs,
            fe.influence.as_ref(),
            &fe.displacement_dofs,
            modes,
            damping,
        )?;
        Ok((fe, model, found))
    }
}

impl Beam {
    /// The beam's modal [`Model`] (kind `beam`, outputs `w(node …)` at the
    /// nodes no support holds, with its [`BeamLayout`]) from [`Beam::modal`];
    /// with a `load` at a node (0 … E) also the static deflection K⁻¹f
    /// projected on the kept modes, η = ΦᵀM w.
    ///
    /// Errors name the field: `modes` (1 … [`MAX_DOF`](crate::MAX_DOF), at
    /// most the free DOFs), the beam's, `damping_ratio`, `static_load.node`
    /// (outside 0 … E, or held by a support), `static_load` (a beam not held).
    pub fn model(
        &self,
        modes: usize,
        damping: &ModalDamping,
        load: Option<PointLoad>,
    ) -> Result<BuiltModel> {
        self.model_with(modes, damping, load, RigidBodyModes::Exclude)
    }

    /// [`Beam::model`] with the rigid-body modes (free-free, pinned-free)
    /// treated by `rigid_body_modes`.
    pub fn model_with(
        &self,
        modes: usize,
        damping: &ModalDamping,
        load: Option<PointLoad>,
        rigid_body_modes: RigidBodyModes,
    ) -> Result<BuiltModel> {
        check_mode_count(modes, None)?;
        let (fe, modal, found) = self.modal_with(modes, damping, rigid_body_modes)?;
        let static_state = match load {
            None => None,
            Some(l) => {
                let field = "static_load.node";
                let last = fe.node_positions.len() - 1;
                if l.at > last {
                    return Err(PlantError::NotIn {
                        field,
                        index: None,
                        what: "node",
                        first: 0,
                        last,
                        got: l.at,
                    });
                }
                let Some(at) = fe.displacement_nodes.iter().position(|&n| n == l.at) else {
                    return Err(PlantError::HeldNode { field, node: l.at });
                };
                let mut f = Mat::zeros(fe.mass.nrows(), 1);
                f[(fe.displacement_dofs[at], 0)] = l.force;
                let w = static_solve(fe.stiffness.as_ref(), f)?;
                Some(project(&modal.shapes, fe.mass.as_ref(), &w))
            }
        };
        let labels = fe
            .displacement_nodes
            .iter()
            .map(|n| format!("w(node {n})"))
            .collect();
        let dofs = fe.mass.nrows();
        let layout = BeamLayout {
            length: self.length,
            node_positions: fe.node_positions,
            supports: self.supports.to_string(),
            displacement_nodes: fe.displacement_nodes,
        };
        let mut model = Model::reduced(ModelKind::Beam, modal, labels, dofs);
        model.beam = Some(layout);
        model.rigid_body = RigidBodySummary::of(found, rigid_body_modes);
        Ok(BuiltModel {
            model,
            static_state,
        })
    }
}
