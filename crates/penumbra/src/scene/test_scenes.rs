//! Scenes for tests of the scene and the integrators.

/// The text of a closed room of triangles (one mesh: the scene's one object) lit by emissive
/// ceiling triangles, with diffuse, Phong, GGX, smooth and rough dielectric surfaces and a
/// floor of `floor_cells`^2 squares (18 triangles with 1, 144 with 8): `extra` lines (the
/// integrator and its settings) come before the geometry.
pub fn room(extra: &str, floor_cells: u32) -> String {
    let mut s = format!(
        "size 12 10\ncamera 0 0 2.5 0 0 0 0 1 0 50\n{extra}\n\
         ambient 0 0 0\nspecular 0 0 0\n"
    );
    let mut v = 0;
    let mut quad = |s: &mut String, c: [[f32; 3]; 4]| {
        for p in c {
            s.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
        }
        s.push_str(&format!(
            "tri {} {} {}\ntri {} {} {}\n",
            v,
            v + 1,
            v + 2,
            v,
            v + 2,
            v + 3
        ));
        v += 4;
    };
    s.push_str("diffuse 0 0 0\nemission 6 5 4\n");
    quad(
        &mut s,
        [
            [-0.3, 0.99, -0.3],
            [0.3, 0.99, -0.3],
            [0.3, 0.99, 0.3],
            [-0.3, 0.99, 0.3],
        ],
    );
    s.push_str("emission 0 0 0\ndiffuse 0.7 0.6 0.5\n");
    quad(
        &mut s,
        [[-1., 1., -1.], [-1., 1., 1.], [1., 1., 1.], [1., 1., -1.]],
    );
    quad(
        &mut s,
        [
            [-1., -1., -1.],
            [1., -1., -1.],
            [1., 1., -1.],
            [-1., 1., -1.],
        ],
    );
    s.push_str("diffuse 0.6 0.1 0.1\n");
    quad(
        &mut s,
        [
            [-1., -1., 1.],
            [-1., -1., -1.],
            [-1., 1., -1.],
            [-1., 1., 1.],
        ],
    );
    s.push_str("diffuse 0.2 0.3 0.4\nspecular 0.5 0.5 0.5\nshininess 30\n");
    quad(
        &mut s,
        [[1., -1., -1.], [1., -1., 1.], [1., 1., 1.], [1., 1., -1.]],
    );
    s.push_str("brdf ggx\nroughness 0.3\ndiffuse 0.3 0.3 0.3\n");
    quad(
        &mut s,
        [
            [-0.6, -0.6, -0.5],
            [0.0, -0.6, -0.5],
            [0.0, 0.0, -0.6],
            [-0.6, 0.0, -0.6],
        ],
    );
    s.push_str("diffuse 0 0 0\nspecular 0 0 0\ntransmission 0.9 0.9 0.9\nior 1.5\n");
    quad(
        &mut s,
        [
            [0.1, -0.5, 0.2],
            [0.6, -0.5, 0.2],
            [0.6, 0.0, 0.1],
            [0.1, 0.0, 0.1],
        ],
    );
    s.push_str("brdf phong\n");
    quad(
        &mut s,
        [
            [-0.5, -0.5, 0.3],
            [-0.1, -0.5, 0.3],
            [-0.1, -0.1, 0.4],
            [-0.5, -0.1, 0.4],
        ],
    );
    s.push_str("transmission 0 0 0\ndiffuse 0.5 0.5 0.5\n");
    let n = floor_cells.max(1);
    for i in 0..n {
        for j in 0..n {
            let (x0, z0) = (
                -1.0 + 2.0 * i as f32 / n as f32,
                -1.0 + 2.0 * j as f32 / n as f32,
            );
            let (x1, z1) = (x0 + 2.0 / n as f32, z0 + 2.0 / n as f32);
            quad(
                &mut s,
                [[x0, -1., z1], [x1, -1., z1], [x1, -1., z0], [x0, -1., z0]],
            );
        }
    }
    s
}
