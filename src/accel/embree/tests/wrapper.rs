//! Tests of the safe wrapper itself: device lifetime, error collection through
//! the callback, and misuse that must come back as `Err`.

use super::*;

fn unit_triangle_geometry(device: &Device) -> Geometry {
    Geometry::triangles(device, &triangle_at(0.0)).expect("geometry")
}

#[test]
fn device_reports_the_version_the_build_script_chose() {
    let d = Device::new().unwrap();
    let major = d.version() / 10_000;
    let expected = if cfg!(embree4) { 4 } else { 3 };
    const { assert!(cfg!(embree3) != cfg!(embree4)) };
    assert_eq!(major, expected);
}

/// `EMBER_EXPECT_EMBREE=MAJOR.MINOR` (set by `.ci/run` for its Embree 4.4 leg):
/// the library that runs is that version, so a leg cannot pass on the wrong
/// Embree because `build.rs` fell back to another install.
#[test]
fn running_embree_is_the_one_asked_for() {
    let Ok(want) = std::env::var("EMBER_EXPECT_EMBREE") else {
        eprintln!("EMBER_EXPECT_EMBREE unset: any Embree will do");
        return;
    };
    let v = Device::new().unwrap().version();
    let got = format!("{}.{}", v / 10_000, v / 100 % 100);
    assert_eq!(got, want, "Embree {v} runs, EMBER_EXPECT_EMBREE={want}");
}

#[test]
fn config_with_nul_is_rejected_and_a_valid_one_accepted() {
    assert!(Device::with_config("threads=1\0verbose=3").is_err());
    let d = Device::with_config("threads=1,verbose=0").unwrap();
    assert!(d.take_errors().is_empty());
}

#[test]
fn embree_errors_reach_the_callback_and_surface_as_err() {
    let device = Device::new().unwrap();
    let g = unit_triangle_geometry(&device);
    let mut b = SceneBuilder::new(&device, Traversal::Fast).unwrap();
    b.attach(&g, 3).unwrap();
    // Embree refuses a second geometry under an id in use; the message comes
    // through the device callback into `check`.
    let err = b.attach(&unit_triangle_geometry(&device), 3).unwrap_err();
    assert!(err.contains("invalid"), "{err}");
    // Collected errors are drained: the next check is clean.
    assert!(device.take_errors().is_empty());
    assert!(b.attach(&g, u32::MAX).is_err());
}

#[test]
fn instance_needs_one_or_two_time_steps() {
    let device = Device::new().unwrap();
    let mut b = SceneBuilder::new(&device, Traversal::Robust).unwrap();
    b.attach(&unit_triangle_geometry(&device), 0).unwrap();
    let proto = Arc::new(b.commit().unwrap());
    assert!(Geometry::instance(&device, &proto, &[]).is_err());
    assert!(Geometry::instance(&device, &proto, &[Affine3A::IDENTITY; 3]).is_err());
    assert!(Geometry::instance(&device, &proto, &[Affine3A::IDENTITY; 2]).is_ok());
}

#[test]
fn scene_outlives_the_handles_it_was_built_from() {
    let scene = {
        let device = Device::new().unwrap();
        let proto = {
            let mut b = SceneBuilder::new(&device, Traversal::Robust).unwrap();
            b.attach(&unit_triangle_geometry(&device), 0).unwrap();
            Arc::new(b.commit().unwrap())
        };
        let mut top = SceneBuilder::new(&device, Traversal::Robust).unwrap();
        let up = Affine3A::from_translation(Vec3::new(0.0, 0.0, 2.0));
        top.attach_instance(&proto, &[up], 7).unwrap();
        top.commit().unwrap()
        // device, proto and the builders are dropped here
    };
    let q = RayQuery::new([0.5, 0.25, 5.0], [0.0, 0.0, -1.0], 0.0, f32::INFINITY, 0.0);
    let h = scene
        .intersect1(&q, false)
        .expect("hit through the instance");
    assert_eq!((h.inst_id, h.geom_id, h.prim_id), (7, 0, 0));
    assert!((h.t - 3.0).abs() < 1e-5 && (h.u - 0.5).abs() < 1e-5);
    assert!(scene.occluded1(&q, true));
    assert!(scene.device().take_errors().is_empty());
}

#[test]
fn direct_geometry_reports_invalid_instance_id() {
    let device = Device::new().unwrap();
    let mut b = SceneBuilder::new(&device, Traversal::Fast).unwrap();
    b.attach(&unit_triangle_geometry(&device), 2).unwrap();
    let scene = b.commit().unwrap();
    let q = RayQuery::new([0.25, 0.25, 1.0], [0.0, 0.0, -1.0], 0.0, f32::INFINITY, 0.0);
    let h = scene.intersect1(&q, true).unwrap();
    assert_eq!((h.geom_id, h.inst_id), (2, u32::MAX));
}

#[test]
fn rays_embree_would_abort_on_are_misses() {
    let device = Device::new().unwrap();
    let mut b = SceneBuilder::new(&device, Traversal::Fast).unwrap();
    b.attach(&unit_triangle_geometry(&device), 0).unwrap();
    let scene = b.commit().unwrap();
    let good = RayQuery::new([0.25, 0.25, 1.0], [0.0, 0.0, -1.0], 0.0, f32::INFINITY, 0.0);
    assert!(good.is_valid() && scene.intersect1(&good, false).is_some());
    let huge = 1e19;
    let bad = [
        RayQuery {
            origin: [f32::NAN, 0.25, 1.0],
            ..good
        },
        RayQuery {
            dir: [0.0, f32::INFINITY, -1.0],
            ..good
        },
        RayQuery {
            origin: [0.25, huge, 1.0],
            ..good
        },
        RayQuery {
            tfar: f32::NAN,
            ..good
        },
    ];
    for q in bad {
        assert!(!q.is_valid(), "{q:?}");
        assert_eq!(scene.intersect1(&q, false), None);
        assert!(!scene.occluded1(&q, false));
    }
    // Sanitised, not rejected: negative/NaN tnear, out-of-shutter or NaN time.
    for q in [
        RayQuery {
            tnear: -3.0,
            ..good
        },
        RayQuery {
            tnear: f32::NAN,
            ..good
        },
        RayQuery { time: 1.5, ..good },
        RayQuery {
            time: f32::NAN,
            ..good
        },
    ] {
        assert!(q.is_valid());
        assert!((scene.intersect1(&q, false).unwrap().t - 1.0).abs() < 1e-6);
    }
    // Degenerate but accepted by Embree: a zero or denormal direction must not
    // trip an assertion either.
    for dir in [[0.0; 3], [1e-40, 0.0, -1e-40], [0.0, 0.0, -1e-30]] {
        let q = RayQuery { dir, ..good };
        assert!(q.is_valid());
        let h = scene.intersect1(&q, false);
        assert_eq!(scene.occluded1(&q, false), h.is_some(), "{q:?}");
    }
    let behind = RayQuery { tnear: 1.5, ..good };
    assert_eq!(scene.intersect1(&behind, false), None);
}

#[test]
fn large_mesh_builds_and_its_last_triangle_is_hit() {
    // A strip of many triangles; the last vertex sits at the end of the
    // (padded) buffer.
    let n = 10_000u32;
    let mut mesh = TriangleMesh::default();
    for i in 0..=n {
        mesh.positions.push(Vec3::new(i as f32, 0.0, 0.0));
        mesh.positions.push(Vec3::new(i as f32, 1.0, 0.0));
    }
    for i in 0..n {
        let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
        mesh.indices.push([a, c, b]);
        mesh.indices.push([b, c, d]);
    }
    let a = build(&[Shape::Mesh(mesh)], &[placed(0, Affine3A::IDENTITY)]);
    let h = a.intersect(&down_at(n as f32 - 0.1, 0.9)).unwrap();
    assert_eq!(h.prim, 2 * n - 1);
    let h = a.intersect(&down_at(0.1, 0.1)).unwrap();
    assert_eq!(h.prim, 0);
}
