//! Closest-hit queries for path-tracing bounce rays on Embree, query kind
//! against query kind: single rays (`rtcIntersect1`, incoherent flag) and
//! 16-ray packets (`rtcIntersect16`) with the incoherent and the coherent
//! flag. This is the measurement behind the wave's choice of incoherent
//! packets for its bounce queue (`EmbreeAccel::intersect_batch`): on 20
//! December 2026 (2 threads, Embree 3.13.5) they ran 1.15× the single-ray
//! rate on the bench box and 1.25× on glossy_area_sphere, and the coherent
//! hint 0.8×. (Earlier runs of the wave had put single rays level with them.)
//!
//! Bounce rays leave each camera ray's hit (8 × 8 pixel tiles, as the wave
//! sees them) in a uniformly random direction on the side of the surface the camera
//! ray came from, `t` in `[1e-3, ∞)`: the second segment of a diffuse path. Each figure
//! is a kind's best of 9 interleaved rounds over all rayon threads
//! (`RAYON_NUM_THREADS` to choose), in Mrays/s, printed as `bounce scene=…
//! kind=… mrays_per_s=…`. `cargo bench --bench bounce`; scenes missing from
//! `../shared` are skipped with a message.

#[path = "../tests/common/shared.rs"]
mod shared;

#[path = "common/rounds.rs"]
mod rounds;

#[cfg(feature = "embree")]
mod run {
    use super::rounds;
    use ember::accel::embree::{EmbreeAccel, PacketWidth, RayQuery, Scene};
    use ember::accel::{Accel, Traversal};
    use ember::diagnostics::bench::BenchRays;
    use ember::integrator::surface::surface_at;
    use ember::math::Rng;
    use glam::Vec3;

    const RAYS: usize = 200_000;
    /// Open boxes seen from inside or through their open side. (The 2018
    /// seed scenes are closed boxes seen from outside: their camera rays stop
    /// on the outer face of the front wall unless culled.)
    const SCENES: [(&str, &str); 2] = [
        ("bench_box", "../bench/cornell-box/cornell_box.xml"),
        (
            "glossy_area_sphere",
            "course-2019/hw6/directLighting/cornellbox_jaroslav_glossy_area_sphere.xml",
        ),
    ];

    /// One bounce ray per camera ray that hits.
    fn bounce_rays(accel: &EmbreeAccel, scene: &ember::scene::Scene) -> Vec<RayQuery> {
        let primary = BenchRays::new(scene, RAYS, 1);
        let mut rng = Rng::new(3, 0xB0);
        primary
            .camera
            .iter()
            .filter_map(|r| {
                let h = accel.intersect(r)?;
                let si = surface_at(scene, r, &h).si;
                // The normal on the side the camera ray arrived from.
                let n = if si.ng.dot(r.dir) > 0.0 {
                    -si.ng
                } else {
                    si.ng
                };
                Some((si.p, n))
            })
            .map(|(p, n)| {
                let z = 1.0 - 2.0 * rng.next_f32();
                let phi = std::f32::consts::TAU * rng.next_f32();
                let s = (1.0 - z * z).max(0.0).sqrt();
                let mut d = Vec3::new(s * phi.cos(), s * phi.sin(), z);
                if d.dot(n) < 0.0 {
                    d = -d;
                }
                RayQuery::new(p.to_array(), d.to_array(), 1e-3, f32::INFINITY, 0.0)
            })
            .collect()
    }

    type Kind<'a> = rounds::Kind<'a, RayQuery>;
    use rounds::timed;

    fn single(scene: &Scene, rays: &[RayQuery]) -> usize {
        rays.iter()
            .filter(|q| scene.intersect1(q, false).is_some())
            .count()
    }

    fn packets(scene: &Scene, rays: &[RayQuery], coherent: bool, width: PacketWidth) -> usize {
        rounds::closest_hit_packets(scene, rays, coherent, width)
    }

    pub fn main() {
        let Some(dir) = super::shared::scenes_root() else {
            return;
        };
        for (name, rel) in SCENES {
            let Some(path) = super::shared::scene_in(&dir, rel) else {
                continue;
            };
            let Some(scene) = rounds::load_scene(name, &path) else {
                continue;
            };
            let accel = EmbreeAccel::new(&scene.shapes, &scene.instances(), Traversal::Fast)
                .expect("Embree builds the scene");
            let rays = bounce_rays(&accel, &scene);
            let e = accel.scene();
            let (w16, w8) = (PacketWidth::Sixteen, PacketWidth::TwoEights);
            let kinds: [Kind<'_>; 5] = [
                ("single", &|c| single(e, c)),
                ("intersect16_incoherent", &|c| packets(e, c, false, w16)),
                ("intersect16_coherent", &|c| packets(e, c, true, w16)),
                ("intersect8x2_incoherent", &|c| packets(e, c, false, w8)),
                ("intersect8x2_coherent", &|c| packets(e, c, true, w8)),
            ];
            for ((kind, _), (mrays, fraction)) in kinds.iter().zip(timed(&rays, &kinds)) {
                println!(
                    "bounce scene={name} rays={} kind={kind} mrays_per_s={mrays:.3} hit={fraction:.3}",
                    rays.len()
                );
            }
        }
    }
}

fn main() {
    #[cfg(feature = "embree")]
    run::main();
    #[cfg(not(feature = "embree"))]
    eprintln!("bounce bench: built without the `embree` feature; nothing to measure");
}
