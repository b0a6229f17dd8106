//! A plotters drawing backend for PNG plots: plotters' bitmap backend for lines and shapes, and
//! text drawn with the embedded DejaVu Sans font through `ab_glyph` (glyph outlines rasterized
//! with coverage, blended into the bitmap). Layout (the space plotters sets aside for labels)
//! uses plotters' own size estimate, as for the SVG plots, so both formats have the same layout.

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use plotters::backend::BitMapBackend;
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::FontTransform;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};
use plotters_bitmap::BitMapBackendError;

/// The bitmap backend with text.
pub struct GlyphBackend<'a> {
    inner: BitMapBackend<'a>,
    font: FontRef<'static>,
}

impl<'a> GlyphBackend<'a> {
    /// A backend drawing into `buf` (RGB, 3 bytes a pixel, `w` x `h`). `Err` if the embedded
    /// font cannot be read (it can).
    pub fn new(buf: &'a mut [u8], (w, h): (u32, u32)) -> Result<GlyphBackend<'a>, String> {
        let font = FontRef::try_from_slice(dejavu::sans::regular()).map_err(|e| e.to_string())?;
        Ok(GlyphBackend {
            inner: BitMapBackend::with_buffer(buf, (w, h)),
            font,
        })
    }
}

type Res = Result<(), DrawingErrorKind<BitMapBackendError>>;

impl DrawingBackend for GlyphBackend<'_> {
    type ErrorType = BitMapBackendError;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> Res {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> Res {
        self.inner.present()
    }
    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> Res {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(&mut self, from: BackendCoord, to: BackendCoord, s: &S) -> Res {
        self.inner.draw_line(from, to, s)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        a: BackendCoord,
        b: BackendCoord,
        s: &S,
        fill: bool,
    ) -> Res {
        self.inner.draw_rect(a, b, s, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        s: &S,
    ) -> Res {
        self.inner.draw_path(path, s)
    }
    fn draw_circle<S: BackendStyle>(&mut self, c: BackendCoord, r: u32, s: &S, fill: bool) -> Res {
        self.inner.draw_circle(c, r, s, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        s: &S,
    ) -> Res {
        self.inner.fill_polygon(vert, s)
    }

    /// Lay the glyphs out on a baseline (advances and kerning of the font), anchor the text's
    /// box as plotters asks (left/centre/right, top/centre/bottom), rotate it by the style's
    /// transform, and blend each glyph's coverage into the bitmap.
    fn draw_text<T: BackendTextStyle>(&mut self, text: &str, style: &T, pos: BackendCoord) -> Res {
        let color = style.color();
        if color.alpha == 0.0 || text.is_empty() {
            return Ok(());
        }
        let scale = PxScale::from((style.size() * 0.95) as f32);
        let sf = self.font.as_scaled(scale);
        let mut caret = 0.0f32;
        let mut last = None;
        let mut glyphs = Vec::new();
        for c in text.chars() {
            let id = sf.glyph_id(c);
            if let Some(prev) = last {
                caret += sf.kern(prev, id);
            }
            glyphs.push(id.with_scale_and_position(scale, point(caret, sf.ascent())));
            caret += sf.h_advance(id);
            last = Some(id);
        }
        let (width, height) = (
            caret.ceil() as i32,
            (sf.ascent() - sf.descent()).ceil() as i32,
        );
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let trans: FontTransform = style.transform();
        let mut pixels = Vec::new();
        for g in glyphs {
            if let Some(o) = self.font.outline_glyph(g) {
                let b = o.px_bounds();
                o.draw(|x, y, cov| {
                    if cov > 0.0 {
                        let gx = b.min.x as i32 + x as i32 + dx;
                        let gy = b.min.y as i32 + y as i32 + dy;
                        pixels.push((gx, gy, cov));
                    }
                });
            }
        }
        for (x, y, cov) in pixels {
            let (x, y) = trans.transform(x, y);
            let c = BackendColor {
                alpha: color.alpha * f64::from(cov.min(1.0)),
                rgb: color.rgb,
            };
            self.inner.draw_pixel((pos.0 + x, pos.1 + y), c)?;
        }
        Ok(())
    }
}
