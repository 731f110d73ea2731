//! From a resolved scene to a DEM world: materials, contact model, walls, periodic axes,
//! the particles a scene starts with.

use dem::{
    AaBox, ContactModel, DVec3, Interaction, Material, MaterialTable, Motion as DemMotion, ParticleInit, Periodicity,
    Plane, RollingModel as DemRolling, Wall as DemWall, WallShape, World, WorldConfig,
};

use crate::scene::Scene;
use crate::scene::model::{Motion, Wall};
use crate::scene::raw::{RollingModel, TangentialModel};

/// The Verlet skin: 1 mm (as the LAMMPS benchmark input), or half the smallest radius when that
/// is smaller, so that small particles do not list far more neighbours than they touch.
pub fn skin_m(smallest_radius_m: f64) -> f64 {
    (0.5 * smallest_radius_m).min(crate::scene::resolve::MAX_SKIN_M)
}

pub fn material_table(scene: &Scene) -> MaterialTable {
    let materials = scene
        .materials
        .iter()
        .map(|m| Material {
            youngs_modulus: m.youngs_modulus_pa,
            poisson_ratio: m.poisson_ratio,
            density: m.density_kg_m3.unwrap_or(0.0),
        })
        .collect();
    let mut table = MaterialTable::new(materials);
    let frictional = scene.contact.tangential == TangentialModel::History;
    for pair in &scene.interactions {
        table.set_interaction(
            pair.materials[0] as u16,
            pair.materials[1] as u16,
            Interaction {
                restitution: pair.restitution,
                friction: if frictional { pair.sliding_friction } else { 0.0 },
                rolling_friction: pair.rolling_friction,
            },
        );
    }
    table
}

pub fn motion(m: &Motion) -> DemMotion {
    match *m {
        Motion::Static => DemMotion::Static,
        Motion::Sinusoidal { amplitude_m, frequency_hz, unit_direction, phase_rad } => DemMotion::Sinusoidal {
            direction: DVec3::from(unit_direction),
            amplitude: amplitude_m,
            omega: 2.0 * std::f64::consts::PI * frequency_hz,
            phase: phase_rad,
            // the wall starts where the scene puts it: x0 + A d (sin(w t + phase) - sin(phase))
            offset: -amplitude_m * phase_rad.sin(),
        },
    }
}

/// The world of a scene with its plain walls and its initial particles (the deck and the
/// feeder are added by the screen).
pub fn world(scene: &Scene, smallest_radius_m: f64) -> World {
    let mut config = WorldConfig::new(scene.dt_s);
    config.gravity = DVec3::from(scene.gravity_m_s2);
    config.periodic =
        Periodicity { x: scene.periodic.x_m.map(|[lo, hi]| (lo, hi)), y: scene.periodic.y_m.map(|[lo, hi]| (lo, hi)) };
    config.skin = skin_m(smallest_radius_m);
    config.model = ContactModel {
        rolling: match scene.contact.rolling {
            RollingModel::None => DemRolling::None,
            RollingModel::Cdt => DemRolling::Cdt,
            RollingModel::Epsd2 => DemRolling::Epsd2,
        },
        limit_force: scene.contact.limit_force,
    };
    let mut world = World::new(config, material_table(scene));
    for wall in &scene.walls {
        let shape = match wall {
            Wall::Plane { point_m, unit_normal, .. } => {
                WallShape::Plane(Plane::new(DVec3::from(*point_m), DVec3::from(*unit_normal)))
            }
            Wall::Box { min_m, max_m, .. } => WallShape::Box(AaBox::new(DVec3::from(*min_m), DVec3::from(*max_m))),
        };
        world.add_wall(DemWall::new(shape, wall.material() as u16).with_motion(motion(wall.motion())));
    }
    if let Some(initial) = &scene.particles {
        let t = &initial.data;
        // a charge on a deck is given in the deck frame
        let to_world = |v: [f64; 3]| match &scene.deck {
            Some(deck) => crate::deck::DeckFrame::new(deck.incline_rad).to_world(DVec3::from(v)),
            None => DVec3::from(v),
        };
        let inits: Vec<ParticleInit> = (0..t.id.len())
            .map(|i| ParticleInit {
                id: t.id[i],
                position: to_world(t.position_m[i]),
                velocity: to_world(t.velocity_m_s[i]),
                omega: to_world(t.angular_velocity_rad_s[i]),
                radius: t.radius_m[i],
                material: initial.material as u16,
            })
            .collect();
        world.add_particles(&inits);
    }
    world
}
