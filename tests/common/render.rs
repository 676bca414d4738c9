//! Renders SVG pictures with resvg and counts their pixels by colour.

/// Renders an SVG with resvg; the counts of its pixels near each of `colours`
/// (RGB), and the image size.
pub fn render(svg: &str, colours: &[[u8; 3]]) -> (Vec<usize>, (u32, u32)) {
    render_in(svg, colours, [0, 0, u32::MAX, u32::MAX])
}

/// [`render`], counting only the pixels of the rectangle `[x0, y0, x1, y1)`.
pub fn render_in(svg: &str, colours: &[[u8; 3]], rect: [u32; 4]) -> (Vec<usize>, (u32, u32)) {
    let tree =
        resvg::usvg::Tree::from_str(svg, &resvg::usvg::Options::default()).expect("the SVG parses");
    let size = tree.size().to_int_size();
    let mut pixmap =
        resvg::tiny_skia::Pixmap::new(size.width(), size.height()).expect("a non-empty image");
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    let counts = colours
        .iter()
        .map(|c| {
            let w = pixmap.width();
            pixmap
                .pixels()
                .iter()
                .enumerate()
                .filter(|(i, _)| {
                    let (x, y) = (*i as u32 % w, *i as u32 / w);
                    (rect[0]..rect[2]).contains(&x) && (rect[1]..rect[3]).contains(&y)
                })
                .filter(|(_, p)| {
                    let q = p.demultiply();
                    [q.red(), q.green(), q.blue()]
                        .iter()
                        .zip(c)
                        .all(|(a, b)| a.abs_diff(*b) <= 12)
                })
                .count()
        })
        .collect();
    (counts, (size.width(), size.height()))
}
