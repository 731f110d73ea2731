//! From a resolved scene to a DEM world: materials, contact model, walls, periodic axes,
//! the particles a scene starts with.

use dem::{
    AaBox, BodyInit, ContactModel, DQuat, DVec3, Interaction, Material, MaterialTable, Motion as DemMotion,
    ParticleInit, Periodicity, Plane, RollingModel as DemRolling, Wall as DemWall, WallShape, World, WorldConfig,
};

use glam::DMat3;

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
        if !t.template.is_empty() {
            add_clump_charge(&mut world, scene, initial);
            return world;
        }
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

/// A charge of clumps (deck frame in the file): one body per row, made from its class's template
/// as the feeder makes it.
fn add_clump_charge(world: &mut World, scene: &Scene, initial: &crate::scene::model::InitialParticles) {
    let (t, classes) = (&initial.data, &scene.feed.as_ref().expect("a clump charge has a feed (checked)").classes);
    let frame = scene.deck.as_ref().map(|deck| crate::deck::DeckFrame::new(deck.incline_rad));
    let to_world = |v: [f64; 3]| frame.as_ref().map_or(DVec3::from(v), |f| f.to_world(DVec3::from(v)));
    // body to deck frame, then deck to world: the deck frame's axes are the world's turned
    let deck_to_world =
        frame.as_ref().map_or(DQuat::IDENTITY, |f| DQuat::from_mat3(&DMat3::from_cols(f.ex, f.ey, f.ez)));
    for i in 0..t.id.len() {
        let clump = &classes[t.size_class[i] as usize].clumps[t.template[i] as usize];
        let [ix, iy, iz] = clump.principal_inertia_kg_m2;
        world.add_body(BodyInit {
            id: t.id[i],
            position: to_world(t.position_m[i]),
            velocity: to_world(t.velocity_m_s[i]),
            omega: to_world(t.angular_velocity_rad_s[i]),
            orientation: deck_to_world * DQuat::from_array(t.orientation[i]),
            mass: clump.mass_kg,
            inertia: DVec3::new(ix, iy, iz),
            spheres: clump.spheres_m.iter().map(|s| (DVec3::new(s[0], s[1], s[2]), s[3])).collect(),
            material: initial.material as u16,
        });
    }
}
