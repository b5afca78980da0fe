use super::*;
use crate::camera::IntegratorDesc;

/// Eye at the origin looking down −z, near plane [−1, 1]² at distance 1, 4×2 pixels.
fn desc() -> CameraDesc {
    CameraDesc {
        id: "1".into(),
        position: Vec3::ZERO,
        gaze: Vec3::NEG_Z,
        up: Vec3::Y,
        near_plane: [-1.0, 1.0, -1.0, 1.0],
        near_distance: 1.0,
        width: 4,
        height: 2,
        samples: 1,
        image_name: "x.png".into(),
        left_handed: false,
        aperture_size: 0.0,
        focus_distance: 0.0,
        tonemap: None,
        integrator: IntegratorDesc::Classic,
    }
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() < 1e-5
}

#[test]
fn rays_through_pixel_centres() {
    let cam = Camera::new(&desc()).unwrap();
    // Top-left pixel centre: x = −1 + 0.5·(2/4) = −0.75, y = 1 − 0.5·(2/2) = 0.5.
    let r = cam.generate_ray(0, 0, &CameraSample::CENTER);
    assert!(close(r.origin, Vec3::ZERO));
    assert!(
        close(r.dir, Vec3::new(-0.75, 0.5, -1.0).normalize()),
        "{r:?}"
    );
    // Bottom-right pixel centre.
    let r = cam.generate_ray(3, 1, &CameraSample::CENTER);
    assert!(
        close(r.dir, Vec3::new(0.75, -0.5, -1.0).normalize()),
        "{r:?}"
    );
    assert!((r.dir.length() - 1.0).abs() < 1e-6);
}

#[test]
fn left_handed_mirrors_x() {
    let mut d = desc();
    d.left_handed = true;
    let cam = Camera::new(&d).unwrap();
    let r = cam.generate_ray(0, 0, &CameraSample::CENTER);
    assert!(
        close(r.dir, Vec3::new(0.75, 0.5, -1.0).normalize()),
        "{r:?}"
    );
}

#[test]
fn rotated_camera_and_asymmetric_plane() {
    // Looking along +x with up +z: right = gaze × up = x × z = −y.
    let mut d = desc();
    d.position = Vec3::new(1.0, 2.0, 3.0);
    d.gaze = Vec3::X;
    d.up = Vec3::Z;
    d.near_plane = [0.0, 2.0, -1.0, 3.0];
    d.near_distance = 2.0;
    d.width = 2;
    d.height = 4;
    let cam = Camera::new(&d).unwrap();
    // Pixel (1, 3) centre: right offset 0 + 1.5·1 = 1.5, up offset 3 − 3.5·1 = −0.5.
    let r = cam.generate_ray(1, 3, &CameraSample::CENTER);
    let want = Vec3::new(2.0, -1.5, -0.5).normalize();
    assert!(close(r.dir, want), "{r:?}");
    let corner = cam.image_plane_point(0.0, 0.0);
    assert!(close(corner, Vec3::new(3.0, 2.0, 6.0)), "{corner}");
}

#[test]
fn time_is_passed_through() {
    let cam = Camera::new(&desc()).unwrap();
    let s = CameraSample {
        time: 0.625,
        ..CameraSample::CENTER
    };
    assert_eq!(cam.generate_ray(1, 1, &s).time, 0.625);
}

#[test]
fn dof_rays_converge_on_the_focal_plane() {
    let mut d = desc();
    d.aperture_size = 0.5;
    d.focus_distance = 7.0;
    let cam = Camera::new(&d).unwrap();
    let pin = Camera::new(&desc()).unwrap();
    let mut rng = Rng::new(5, 0);
    for (px, py) in [(0, 0), (3, 1), (2, 0)] {
        let film = rng.next_2d();
        let centre = pin.generate_ray(
            px,
            py,
            &CameraSample {
                film,
                ..CameraSample::CENTER
            },
        );
        // The pinhole ray meets the plane z = −7 here.
        let focus = centre.at(7.0 / -centre.dir.z);
        let mut spread = 0.0f32;
        for _ in 0..50 {
            let s = CameraSample {
                film,
                lens: rng.next_2d(),
                time: 0.0,
            };
            let r = cam.generate_ray(px, py, &s);
            // Origins lie on the lens square around the eye, in the z = 0 plane.
            assert!(r.origin.z.abs() < 1e-6);
            assert!(r.origin.x.abs() <= 0.25 + 1e-6 && r.origin.y.abs() <= 0.25 + 1e-6);
            spread = spread.max(r.origin.length());
            let p = r.at(7.0 / -r.dir.z);
            assert!(
                close(p, focus) || (p - focus).length() < 1e-4,
                "{p} vs {focus}"
            );
        }
        assert!(spread > 0.1, "lens samples should spread over the aperture");
    }
}

#[test]
fn invalid_cameras_are_errors() {
    let mut d = desc();
    d.width = 0;
    assert!(matches!(Camera::new(&d), Err(CameraError::EmptyImage(_))));
    let mut d = desc();
    d.up = Vec3::NEG_Z;
    assert!(matches!(
        Camera::new(&d),
        Err(CameraError::DegenerateBasis(_))
    ));
    let mut d = desc();
    d.near_plane = [1.0, 1.0, -1.0, 1.0];
    assert!(Camera::new(&d).is_err());
    let mut d = desc();
    d.aperture_size = 1.0;
    assert!(matches!(Camera::new(&d), Err(CameraError::BadLens(_))));
    let mut d = desc();
    d.near_distance = f32::NAN;
    assert!(Camera::new(&d).is_err());
}

#[test]
fn screen_uv_inverts_ray_generation() {
    let cam = Camera::new(&desc()).unwrap();
    let r = cam.generate_ray(3, 0, &CameraSample::CENTER);
    let uv = cam.screen_uv(r.dir).unwrap();
    assert!((uv - Vec2::new(3.5 / 4.0, 0.25)).length() < 1e-5, "{uv}");
    assert!(cam.screen_uv(Vec3::Z).is_none());
}

#[test]
fn stratified_samples_cover_each_cell_once() {
    let mut rng = Rng::new(11, 2);
    let mut out = Vec::new();
    stratified_samples(16, &mut rng, &mut out);
    assert_eq!(out.len(), 16);
    let mut seen = [0u32; 16];
    for s in &out {
        assert!((0.0..1.0).contains(&s.x) && (0.0..1.0).contains(&s.y));
        seen[(s.y * 4.0) as usize * 4 + (s.x * 4.0) as usize] += 1;
    }
    assert_eq!(seen, [1; 16]);
    // Not perfectly regular: jitter moves samples off the cell centres.
    assert!(out.iter().any(|s| ((s.x * 4.0).fract() - 0.5).abs() > 0.05));
}

#[test]
fn stratified_leftovers_and_single_sample() {
    let mut rng = Rng::new(3, 9);
    let mut out = Vec::new();
    stratified_samples(10, &mut rng, &mut out);
    assert_eq!(out.len(), 10);
    // First 9 stratified on a 3×3 grid.
    let mut seen = [0u32; 9];
    for s in &out[..9] {
        seen[(s.y * 3.0) as usize * 3 + (s.x * 3.0) as usize] += 1;
    }
    assert_eq!(seen, [1; 9]);
    stratified_samples(1, &mut rng, &mut out);
    assert_eq!(out, vec![Vec2::splat(0.5)]);
    stratified_samples(0, &mut rng, &mut out);
    assert!(out.is_empty());
}
