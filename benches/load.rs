//! Scene loading time for 100 000 spheres written on one XML line: locating
//! elements must stay linear in the line's length (issue 10; it was quadratic,
//! over 30 s). `cargo bench --bench load`.

use criterion::Criterion;
use ember::scene::{LoadOptions, load};
use std::hint::black_box;
use std::time::Duration;

const SPHERES: usize = 100_000;

/// A scene with `n` spheres, all on one line.
fn one_line_scene(n: usize) -> String {
    let spheres: String = (1..=n)
        .map(|i| {
            format!("<Sphere id=\"{i}\"><Material>1</Material><Center>1</Center><Radius>0.5</Radius></Sphere>")
        })
        .collect();
    format!(
        "<Scene><Cameras><Camera id=\"1\"><Position>0 0 10</Position><Gaze>0 0 -1</Gaze>\
         <Up>0 1 0</Up><NearPlane>-1 1 -1 1</NearPlane><NearDistance>1</NearDistance>\
         <ImageResolution>8 8</ImageResolution><ImageName>x.png</ImageName></Camera></Cameras>\
         <Materials><Material id=\"1\"><DiffuseReflectance>1 1 1</DiffuseReflectance></Material>\
         </Materials><VertexData>0 0 0</VertexData><Objects>{spheres}</Objects></Scene>"
    )
}

fn main() {
    let dir = std::env::temp_dir().join(format!("ember-bench-load-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp folder");
    let path = dir.join("one_line.xml");
    std::fs::write(&path, one_line_scene(SPHERES)).expect("write scene");
    let mut c = Criterion::default()
        .sample_size(10)
        .measurement_time(Duration::from_secs(20))
        .configure_from_args();
    c.bench_function("load 100k spheres on one line", |b| {
        b.iter(|| black_box(load(&path, &LoadOptions::default()).expect("scene loads")))
    });
    c.final_summary();
    let _ = std::fs::remove_dir_all(&dir);
}
