#include "render/snapshot.h"

#include <GL/osmesa.h>
#include <GL/gl.h>
#include <ft2build.h>
#include FT_FREETYPE_H
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace tribo {

Rgb charge_colour(double t) {
  t = std::max(-1.0, std::min(1.0, t));
  const Rgb middle{0.97, 0.97, 0.97}, negative{0.17, 0.32, 0.80}, positive{0.80, 0.10, 0.12};
  const Rgb& end = t < 0 ? negative : positive;
  const double a = std::fabs(t);
  return {middle[0] + a * (end[0] - middle[0]), middle[1] + a * (end[1] - middle[1]),
          middle[2] + a * (end[2] - middle[2])};
}

Camera camera_from_name(const std::string& name) {
  if (name == "side") return Camera::kSide;
  if (name == "oblique") return Camera::kOblique;
  if (name == "top") return Camera::kTop;
  throw std::invalid_argument("camera '" + name + "' is not known; allowed: side, oblique, top");
}

struct SnapshotRenderer::Gl {
  OSMesaContext context = nullptr;
  GLuint sphere = 0;  // display list: a unit sphere with normals
  FT_Library fonts = nullptr;
  FT_Face face = nullptr;
};

namespace {


}  // namespace

SnapshotRenderer::SnapshotRenderer(const SnapshotOptions& o) : options_(o), gl_(new Gl) {
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
    throw std::runtime_error("snapshot size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                             " is outside 16x16 to 8192x8192 pixels");
  gl_->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!gl_->context) throw std::runtime_error("OSMesa: cannot create a context");
  framebuffer_.resize(std::size_t(o.width) * o.height * 4);
  image_.resize(framebuffer_.size());
  if (!OSMesaMakeCurrent(gl_->context, framebuffer_.data(), GL_UNSIGNED_BYTE, o.width, o.height))
    throw std::runtime_error("OSMesa: cannot make the context current");
  // the unit sphere, once: 24 × 16 quads with normals, enough for a smooth 2 mm bead at 1280 × 720
  gl_->sphere = glGenLists(1);
  glNewList(gl_->sphere, GL_COMPILE);
  const int slices = 24, stacks = 16;
  for (int i = 0; i < stacks; ++i) {
    const double a0 = M_PI * (double(i) / stacks - 0.5), a1 = M_PI * (double(i + 1) / stacks - 0.5);
    glBegin(GL_QUAD_STRIP);
    for (int j = 0; j <= slices; ++j) {
      const double b = 2 * M_PI * j / slices;
      for (double a : {a1, a0}) {
        const double x = std::cos(a) * std::cos(b), y = std::cos(a) * std::sin(b), z = std::sin(a);
        glNormal3d(x, y, z);
        glVertex3d(x, y, z);
      }
    }
    glEnd();
  }
  glEndList();
  if (FT_Init_FreeType(&gl_->fonts) || FT_New_Face(gl_->fonts, o.font.c_str(), 0, &gl_->face))
    throw std::runtime_error("font " + o.font + " cannot be loaded (Debian package fonts-dejavu-core)");
}

SnapshotRenderer::~SnapshotRenderer() {
  if (gl_->face) FT_Done_Face(gl_->face);
  if (gl_->fonts) FT_Done_FreeType(gl_->fonts);
  if (gl_->context) OSMesaDestroyContext(gl_->context);
}

void SnapshotRenderer::setup_camera(const SnapshotScene& scene) {
  using Eigen::Vector3d;
  const double r = options_.box_radius, h = options_.wall_height, zp = scene.plate_displacement;
  const double fov = 30.0 * M_PI / 180, aspect = double(options_.width) / options_.height;
  // eye direction (from the target toward the eye) and up vector per view
  Vector3d toward_eye(0, -1, 0), up(0, 0, 1), target(0, 0, zp + 0.5 * h);
  if (options_.camera == Camera::kOblique) {
    const double elevation = 30 * M_PI / 180, azimuth = -60 * M_PI / 180;
    toward_eye = {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                  std::sin(elevation)};
    target.z() = zp + 0.35 * h;
  } else if (options_.camera == Camera::kTop) {
    toward_eye = {0, 0, 1};
    up = {0, 1, 0};
  }
  // far enough to see the whole box (its bounding sphere) in the narrower of the two angles
  const double bound = std::sqrt(r * r + 0.25 * h * h) * 1.15;
  const double half = std::min(fov / 2, std::atan(std::tan(fov / 2) * aspect));
  const double distance = bound / std::sin(half);
  const Vector3d eye = target + distance * toward_eye;
  // look-at: the camera's forward, side and up axes as rows, then the eye moved to the origin
  const Vector3d forward = (target - eye).normalized();
  const Vector3d side = forward.cross(up).normalized();
  const Vector3d camera_up = side.cross(forward);
  modelview_.setIdentity();
  modelview_.block<1, 3>(0, 0) = side.transpose();
  modelview_.block<1, 3>(1, 0) = camera_up.transpose();
  modelview_.block<1, 3>(2, 0) = -forward.transpose();
  modelview_.block<3, 1>(0, 3) = -(modelview_.block<3, 3>(0, 0) * eye);
  // perspective (glFrustum's form), the near plane kept off the eye
  const double n = distance - 2 * bound, f = distance + 2 * bound, near = std::max(n, distance * 0.05);
  const double t = 1 / std::tan(fov / 2);
  projection_.setZero();
  projection_(0, 0) = t / aspect;
  projection_(1, 1) = t;
  projection_(2, 2) = (f + near) / (near - f);
  projection_(2, 3) = 2 * f * near / (near - f);
  projection_(3, 2) = -1;
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(projection_.data());  // Eigen's default storage is column-major, as OpenGL's
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixd(modelview_.data());
}

bool SnapshotRenderer::project(double x, double y, double z, double& px, double& py) const {
  const Eigen::Vector4d clip = projection_ * (modelview_ * Eigen::Vector4d(x, y, z, 1));
  if (clip.w() <= 0) return false;
  px = (clip.x() / clip.w() * 0.5 + 0.5) * options_.width;
  py = (1 - (clip.y() / clip.w() * 0.5 + 0.5)) * options_.height;
  return true;
}

void SnapshotRenderer::draw_box(const SnapshotScene& scene) {
  const double r = options_.box_radius, h = options_.wall_height, zp = scene.plate_displacement;
  glDisable(GL_LIGHTING);
  // the plate: a grey disc just below the beads' contact plane
  glColor3d(0.62, 0.63, 0.66);
  glBegin(GL_TRIANGLE_FAN);
  glVertex3d(0, 0, zp - 1e-5);
  for (int k = 0; k <= 96; ++k) glVertex3d(r * std::cos(2 * M_PI * k / 96), r * std::sin(2 * M_PI * k / 96), zp - 1e-5);
  glEnd();
  // the cylinder's outline: two rims and a few generators
  glColor3d(0.25, 0.33, 0.50);
  glLineWidth(std::max(1.0f, options_.height / 480.0f));
  for (double z : {zp, zp + h}) {
    glBegin(GL_LINE_LOOP);
    for (int k = 0; k < 96; ++k) glVertex3d(r * std::cos(2 * M_PI * k / 96), r * std::sin(2 * M_PI * k / 96), z);
    glEnd();
  }
  glBegin(GL_LINES);
  for (int k = 0; k < 8; ++k) {
    const double a = 2 * M_PI * k / 8 + M_PI / 8;
    glVertex3d(r * std::cos(a), r * std::sin(a), zp);
    glVertex3d(r * std::cos(a), r * std::sin(a), zp + h);
  }
  glEnd();
}

void SnapshotRenderer::draw_beads(const Beads& b) {
  double scale = options_.charge_scale;
  if (scale <= 0) {
    for (double q : b.charge) scale = std::max(scale, std::fabs(q));
    if (scale == 0) scale = 1e-12;  // an uncharged bed: everything at the map's centre
  }
  scale_used_ = scale;
  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT0);
  glEnable(GL_NORMALIZE);
  glEnable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT, GL_AMBIENT_AND_DIFFUSE);
  glShadeModel(GL_SMOOTH);
  // a light at the eye, a little up and to the left: the bead facing the viewer is brightest at its
  // centre; no specular term, so shading scales the colour and keeps its hue
  glPushMatrix();
  glLoadIdentity();
  const GLfloat light_direction[4] = {-0.25f, 0.35f, 1.0f, 0.0f};
  glLightfv(GL_LIGHT0, GL_POSITION, light_direction);
  glPopMatrix();
  const GLfloat ambient[4] = {0.28f, 0.28f, 0.28f, 1}, diffuse[4] = {0.72f, 0.72f, 0.72f, 1}, none[4] = {0, 0, 0, 1};
  glLightfv(GL_LIGHT0, GL_AMBIENT, ambient);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
  glLightfv(GL_LIGHT0, GL_SPECULAR, none);
  const GLfloat global_ambient[4] = {0, 0, 0, 1};
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, global_ambient);
  glMaterialfv(GL_FRONT, GL_SPECULAR, none);
  for (std::size_t i = 0; i < b.size(); ++i) {
    const Rgb c = charge_colour(b.charge[i] / scale);
    glColor3d(c[0], c[1], c[2]);
    glPushMatrix();
    glTranslated(b.x[i], b.y[i], b.z[i]);
    glScaled(b.radius[i], b.radius[i], b.radius[i]);
    glCallList(gl_->sphere);
    glPopMatrix();
  }
  glDisable(GL_LIGHTING);
}

void SnapshotRenderer::text(const std::string& s, int x, int baseline, int size, const Rgb& colour) {
  // FreeType glyphs blended into the image (top row first)
  FT_Set_Pixel_Sizes(gl_->face, 0, size);
  const int w = options_.width, h = options_.height;
  for (unsigned char ch : s) {
    if (FT_Load_Char(gl_->face, ch, FT_LOAD_RENDER)) continue;
    const FT_GlyphSlot g = gl_->face->glyph;
    for (unsigned row = 0; row < g->bitmap.rows; ++row)
      for (unsigned col = 0; col < g->bitmap.width; ++col) {
        const int px = x + g->bitmap_left + int(col), py = baseline - g->bitmap_top + int(row);
        if (px < 0 || py < 0 || px >= w || py >= h) continue;
        const double a = g->bitmap.buffer[row * g->bitmap.pitch + col] / 255.0;
        std::uint8_t* p = &image_[(std::size_t(py) * w + px) * 4];
        for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>(std::lround(p[k] * (1 - a) + 255 * colour[k] * a));
      }
    x += g->advance.x >> 6;
  }
}

void SnapshotRenderer::draw_overlay(const SnapshotScene& scene, std::size_t beads) {
  const int w = options_.width, h = options_.height;
  const int size = std::max(10, h / 36);
  const Rgb ink{0.1, 0.1, 0.12};
  char line[160];
  std::snprintf(line, sizeof line, "t = %.3f s", scene.time);
  text(line, size, 2 * size, size, ink);
  if (scene.bed_mass > 0) {
    std::snprintf(line, sizeof line, "bed %.3g g, %zu beads", scene.bed_mass * 1e3, beads);
    text(line, size, 2 * size + size * 3 / 2, size, ink);
  }
  // the colour bar: right edge, +scale at the top, labelled in nC
  const int bar_w = std::max(8, w / 64), bar_h = h / 2, bar_x = w - 5 * size - bar_w, bar_y = (h - bar_h) / 2;
  for (int y = 0; y < bar_h; ++y) {
    const Rgb c = charge_colour(1 - 2.0 * y / (bar_h - 1));
    for (int x = 0; x < bar_w; ++x) {
      std::uint8_t* p = &image_[(std::size_t(bar_y + y) * w + bar_x + x) * 4];
      for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>(std::lround(255 * c[k]));
    }
  }
  const double nc = scale_used_ * 1e9;
  for (int tick = 0; tick < 3; ++tick) {
    const double value = nc * (1 - tick);
    const int y = bar_y + tick * (bar_h - 1) / 2;
    if (tick == 1) std::snprintf(line, sizeof line, "0");
    else std::snprintf(line, sizeof line, "%+.3g", value);
    text(line, bar_x + bar_w + size / 3, y + size / 3, size * 4 / 5, ink);
  }
  text("charge (nC)", bar_x - 2 * size, bar_y - size, size * 4 / 5, ink);
}

void SnapshotRenderer::render(const Beads& beads, const SnapshotScene& scene) {
  OSMesaMakeCurrent(gl_->context, framebuffer_.data(), GL_UNSIGNED_BYTE, options_.width, options_.height);
  glViewport(0, 0, options_.width, options_.height);
  const Rgb bg = background();
  glClearColor(float(bg[0]), float(bg[1]), float(bg[2]), 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  setup_camera(scene);
  draw_box(scene);
  draw_beads(beads);
  glFinish();
  // GL's rows run bottom to top
  const std::size_t row = std::size_t(options_.width) * 4;
  for (int y = 0; y < options_.height; ++y)
    std::copy_n(&framebuffer_[(options_.height - 1 - y) * row], row, &image_[y * row]);
  draw_overlay(scene, beads.size());
}

Rgb SnapshotRenderer::pixel(int x, int y) const {
  const std::uint8_t* p = &image_[(std::size_t(y) * options_.width + x) * 4];
  return {p[0] / 255.0, p[1] / 255.0, p[2] / 255.0};
}

void SnapshotRenderer::write_png(const std::string& path) const {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + path);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    throw std::runtime_error("PNG encoding failed for " + path);
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, options_.width, options_.height, 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < options_.height; ++y)
    png_write_row(png, const_cast<png_bytep>(&image_[std::size_t(y) * options_.width * 4]));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + path);
}

}  // namespace tribo
