//! Shadow-ray occlusion on Embree, query kind against query kind: single rays
//! (`rtcOccluded1`), occlusion packets (`rtcOccluded16`, which the wrapper
//! always traverses as incoherent rays, see `src/accel/embree/packet.rs`) and
//! closest-hit packets (`rtcIntersect16` with the coherent flag, the stand-in
//! the wrapper used while occlusion packets hung).
//!
//! Shadow rays run over `t` in `[1e-3, 1 − 1e-3]` from each camera ray's hit
//! (8 × 8 pixel tiles, so neighbouring rays are coherent) to the centre of the
//! scene's bounds (`coherent`), or from each random ray's hit to a random
//! point in the middle half of the bounds (`incoherent`, as shadow rays of
//! later path vertices to an area light would be). Each
//! figure is a kind's best of 9 interleaved rounds over all rayon threads
//! (`RAYON_NUM_THREADS` to choose), in Mrays/s, printed as
//! `occlusion scene=… set=… kind=… mrays_per_s=…`. `cargo bench --bench
//! occlusion`; scenes missing from `../shared/scenes` are skipped with a
//! message.

#[path = "../tests/common/shared.rs"]
mod shared;

#[path = "common/rounds.rs"]
mod rounds;

#[cfg(feature = "embree")]
mod run {
    use super::rounds;
    use ember::accel::embree::{EmbreeAccel, PACKET, PacketWidth, RayQuery, Scene};
    use ember::accel::{Accel, Traversal};
    use ember::diagnostics::bench::BenchRays;
    use ember::geometry::Ray;
    use ember::math::Rng;
    use glam::Vec3;

    const RAYS: usize = 100_000;
    const SCENES: [(&str, &str); 2] = [
        (
            "glossy_area_sphere",
            "course-2019/hw6/directLighting/cornellbox_jaroslav_glossy_area_sphere.xml",
        ),
        ("spheres", "course-2019/hw1/spheres.xml"),
    ];

    /// One shadow ray per primary ray that hits: from the hit to `light()`.
    fn shadow_rays(
        accel: &EmbreeAccel,
        primary: &[Ray],
        mut light: impl FnMut() -> Vec3,
    ) -> Vec<RayQuery> {
        primary
            .iter()
            .filter_map(|r| accel.intersect(r).map(|h| r.at(h.t)))
            .map(|p| {
                let d = light() - p;
                RayQuery::new(p.to_array(), d.to_array(), 1e-3, 1.0 - 1e-3, 0.0)
            })
            .collect()
    }

    type Kind<'a> = rounds::Kind<'a, RayQuery>;
    use rounds::timed;

    fn single(scene: &Scene, rays: &[RayQuery], coherent: bool) -> usize {
        rays.iter().filter(|q| scene.occluded1(q, coherent)).count()
    }

    fn occlusion_packets(scene: &Scene, rays: &[RayQuery], width: PacketWidth) -> usize {
        let mut out = [false; PACKET];
        rays.chunks(PACKET)
            .map(|c| {
                scene.occluded16(c, &mut out, width);
                out[..c.len()].iter().filter(|&&b| b).count()
            })
            .sum()
    }

    fn closest_hit_packets(scene: &Scene, rays: &[RayQuery]) -> usize {
        rounds::closest_hit_packets(scene, rays, true, PacketWidth::Sixteen)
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
            let instances = scene.instances();
            let accel = EmbreeAccel::new(&scene.shapes, &instances, Traversal::Robust)
                .expect("Embree builds the scene");
            let (lo, hi) = ember::diagnostics::raygen::scene_bounds(&scene.shapes, &instances)
                .expect("scene has geometry");
            let primary = BenchRays::new(&scene, RAYS, 1);
            let mut rng = Rng::new(2, 0x5AD0);
            let mut random_light = || {
                let u = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
                lo + (hi - lo) * (0.25 + 0.5 * u)
            };
            let sets = [
                (
                    "coherent",
                    shadow_rays(&accel, &primary.camera, || 0.5 * (lo + hi)),
                ),
                (
                    "incoherent",
                    shadow_rays(&accel, &primary.incoherent, &mut random_light),
                ),
            ];
            let e = accel.scene();
            for (set, shadow) in &sets {
                let kinds: [Kind<'_>; 5] = [
                    ("single", &|c| single(e, c, false)),
                    ("single_coherent_flag", &|c| single(e, c, true)),
                    ("occluded16", &|c| {
                        occlusion_packets(e, c, PacketWidth::Sixteen)
                    }),
                    ("occluded8x2", &|c| {
                        occlusion_packets(e, c, PacketWidth::TwoEights)
                    }),
                    ("intersect16", &|c| closest_hit_packets(e, c)),
                ];
                for ((kind, _), (mrays, fraction)) in kinds.iter().zip(timed(shadow, &kinds)) {
                    println!(
                        "occlusion scene={name} set={set} rays={} kind={kind} \
                         mrays_per_s={mrays:.3} occluded={fraction:.3}",
                        shadow.len()
                    );
                }
            }
        }
    }
}

fn main() {
    #[cfg(feature = "embree")]
    run::main();
    #[cfg(not(feature = "embree"))]
    eprintln!("occlusion bench: built without the `embree` feature; nothing to measure");
}
