#include "easel/sim/renderer.hpp"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "egl_context.hpp"

namespace easel::sim {
namespace {

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
uniform mat4 model_view;
uniform mat4 projection;
out vec3 n_view;
out vec3 p_view;
out vec2 uv_frag;
void main() {
  uv_frag = uv;
  vec4 p = model_view * vec4(position, 1.0);
  p_view = p.xyz;
  n_view = mat3(model_view) * normal;  // rigid: no inverse-transpose needed
  gl_Position = projection * p;
}
)";

// A headlight: surfaces facing the camera are brightest, whichever side of a triangle is seen.
constexpr const char* kFragmentShader = R"(#version 330 core
in vec3 n_view;
in vec3 p_view;
in vec2 uv_frag;
uniform vec3 rgb;
uniform bool textured;
uniform sampler2D image;
uniform uint object_id;
uniform float ambient;
layout(location = 0) out vec4 colour;
layout(location = 1) out uint id;
void main() {
  float facing = abs(dot(normalize(n_view), normalize(p_view)));
  vec3 albedo = textured ? texture(image, uv_frag).rgb : rgb;
  colour = vec4(albedo * (ambient + (1.0 - ambient) * facing), 1.0);
  id = object_id;
}
)";

struct GpuMesh {
  GLuint vao = 0;
  GLuint vbo = 0;
  GLsizei vertex_count = 0;
  GLuint texture = 0;  // 0: flat colour
  bool has_uv = false;
  Eigen::Vector3f rgb = Eigen::Vector3f::Ones();
  std::uint32_t id = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  bool visible = true;
};

// Projection of OpenCV pinhole pixels (centres at integer u, v; v down) into GL clip space, with
// v flipped so that row 0 of the read-back image (after the vertical flip) is the top row.
Eigen::Matrix4f projection(const Camera& c) {
  const auto& k = c.intrinsics;
  const double w = k.width;
  const double h = k.height;
  const double n = c.near_m;
  const double f = c.far_m;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2.0 * k.fx / w;
  p(0, 2) = 2.0 * (k.cx + 0.5) / w - 1.0;
  p(1, 1) = -2.0 * k.fy / h;
  p(1, 2) = 1.0 - 2.0 * (k.cy + 0.5) / h;
  p(2, 2) = (f + n) / (f - n);
  p(2, 3) = -2.0 * f * n / (f - n);
  p(3, 2) = 1.0;
  return p.cast<float>();
}

}  // namespace

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& world_up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(world_up);
  if (x.norm() < 1e-9) x = z.unitOrthogonal();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // image down
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

struct Renderer::Impl {
  explicit Impl(RendererOptions o) : options(std::move(o)) {}
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  RendererOptions options;
  detail::EglContext egl;
  std::string gl_renderer;
  GLuint program = 0;
  GLint u_model_view = -1, u_projection = -1, u_rgb = -1, u_id = -1, u_ambient = -1,
        u_textured = -1, u_image = -1;
  GLuint fbo = 0;
  GLuint rb_colour = 0, rb_id = 0, rb_depth = 0;
  int fbo_width = 0, fbo_height = 0;
  std::vector<GpuMesh> meshes;

  const detail::GlFunctions& gl() const { return egl.gl(); }

  GLuint compile(GLenum type, const char* source) {
    const GLuint s = gl().CreateShader(type);
    gl().ShaderSource(s, 1, &source, nullptr);
    gl().CompileShader(s);
    GLint ok = 0;
    gl().GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (ok != GL_TRUE) {
      char log[1024] = {};
      gl().GetShaderInfoLog(s, sizeof log, nullptr, log);
      gl().DeleteShader(s);
      throw RendererUnavailable(std::string("renderer: shader does not compile: ") + log);
    }
    return s;
  }

  void build_program() {
    const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
    program = gl().CreateProgram();
    gl().AttachShader(program, vs);
    gl().AttachShader(program, fs);
    gl().LinkProgram(program);
    gl().DeleteShader(vs);
    gl().DeleteShader(fs);
    GLint ok = 0;
    gl().GetProgramiv(program, GL_LINK_STATUS, &ok);
    if (ok != GL_TRUE) {
      char log[1024] = {};
      gl().GetProgramInfoLog(program, sizeof log, nullptr, log);
      throw RendererUnavailable(std::string("renderer: shader program does not link: ") + log);
    }
    u_model_view = gl().GetUniformLocation(program, "model_view");
    u_projection = gl().GetUniformLocation(program, "projection");
    u_rgb = gl().GetUniformLocation(program, "rgb");
    u_id = gl().GetUniformLocation(program, "object_id");
    u_ambient = gl().GetUniformLocation(program, "ambient");
    u_textured = gl().GetUniformLocation(program, "textured");
    u_image = gl().GetUniformLocation(program, "image");
  }

  void release_framebuffer() {
    if (fbo == 0) return;
    gl().DeleteFramebuffers(1, &fbo);
    const GLuint rbs[] = {rb_colour, rb_id, rb_depth};
    gl().DeleteRenderbuffers(3, rbs);
    fbo = rb_colour = rb_id = rb_depth = 0;
  }

  void ensure_framebuffer(int width, int height) {
    if (fbo != 0 && width == fbo_width && height == fbo_height) return;
    release_framebuffer();
    gl().GenFramebuffers(1, &fbo);
    gl().BindFramebuffer(GL_FRAMEBUFFER, fbo);
    auto attach = [&](GLuint& rb, GLenum format, GLenum attachment) {
      gl().GenRenderbuffers(1, &rb);
      gl().BindRenderbuffer(GL_RENDERBUFFER, rb);
      gl().RenderbufferStorage(GL_RENDERBUFFER, format, width, height);
      gl().FramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, rb);
    };
    attach(rb_colour, GL_RGBA8, GL_COLOR_ATTACHMENT0);
    attach(rb_id, GL_R32UI, GL_COLOR_ATTACHMENT1);
    attach(rb_depth, GL_DEPTH_COMPONENT24, GL_DEPTH_ATTACHMENT);
    const GLenum status = gl().CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      release_framebuffer();
      throw RendererUnavailable("renderer: the offscreen framebuffer is incomplete (status " +
                                std::to_string(status) + ")");
    }
    const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    gl().DrawBuffers(2, buffers);
    fbo_width = width;
    fbo_height = height;
  }

  GpuMesh& mesh_at(int handle) {
    if (handle < 0 || handle >= static_cast<int>(meshes.size())) {
      throw std::invalid_argument("Renderer: unknown mesh handle " + std::to_string(handle));
    }
    return meshes[static_cast<std::size_t>(handle)];
  }

  ~Impl() {
    try {
      egl.make_current();
      release_framebuffer();
      for (auto& m : meshes) {
        gl().DeleteBuffers(1, &m.vbo);
        gl().DeleteVertexArrays(1, &m.vao);
        if (m.texture != 0) gl().DeleteTextures(1, &m.texture);
      }
      if (program != 0) gl().DeleteProgram(program);
    } catch (const RendererUnavailable&) {
      // The context is gone; so are its objects.
    }
  }
};

RendererProbe probe_renderer() {
  try {
    Renderer r;
    return {true, "", r.gl_renderer()};
  } catch (const RendererUnavailable& e) {
    return {false, e.what(), ""};
  }
}

Renderer::Renderer(RendererOptions options) {
  if (!options.background_rgb.allFinite() || options.background_rgb.minCoeff() < 0.0 ||
      options.background_rgb.maxCoeff() > 1.0) {
    throw std::invalid_argument("RendererOptions.background_rgb: must lie in [0, 1]");
  }
  if (!(options.ambient >= 0.0 && options.ambient <= 1.0)) {
    throw std::invalid_argument("RendererOptions.ambient: must lie in [0, 1]");
  }
  impl_ = std::make_unique<Impl>(options);
  const auto* name = reinterpret_cast<const char*>(impl_->gl().GetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(impl_->gl().GetString(GL_VERSION));
  impl_->gl_renderer = std::string(name != nullptr ? name : "?") + ", OpenGL " +
                       (version != nullptr ? version : "?") + ", " + impl_->egl.platform();
  impl_->build_program();
  impl_->gl().Enable(GL_DEPTH_TEST);
}

Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

const std::string& Renderer::gl_renderer() const {
  return impl_->gl_renderer;
}
int Renderer::mesh_count() const {
  return static_cast<int>(impl_->meshes.size());
}

int Renderer::add_mesh(const TriangleMesh& mesh, const Eigen::Vector3d& rgb, std::uint32_t id,
                       const Eigen::Isometry3d& pose) {
  if (!rgb.allFinite() || rgb.minCoeff() < 0.0 || rgb.maxCoeff() > 1.0) {
    throw std::invalid_argument("Renderer::add_mesh: rgb must lie in [0, 1]");
  }
  return upload(mesh, nullptr, rgb, id, pose);
}

int Renderer::add_textured_mesh(const TriangleMesh& mesh, const std::vector<Eigen::Vector2d>& uv,
                                const cv::Mat& texture_bgr, std::uint32_t id,
                                const Eigen::Isometry3d& pose) {
  if (uv.size() != mesh.vertices.size()) {
    throw std::invalid_argument("Renderer::add_textured_mesh: uv: expected one per vertex (" +
                                std::to_string(mesh.vertices.size()) + "), got " +
                                std::to_string(uv.size()));
  }
  const int handle = upload(mesh, &uv, Eigen::Vector3d::Ones(), id, pose);
  try {
    set_texture(handle, texture_bgr);
  } catch (...) {
    impl_->meshes[static_cast<std::size_t>(handle)].visible = false;
    throw;
  }
  return handle;
}

void Renderer::set_texture(int handle, const cv::Mat& texture_bgr) {
  GpuMesh& m = impl_->mesh_at(handle);
  if (texture_bgr.empty() || texture_bgr.type() != CV_8UC3 || texture_bgr.cols > 16384 ||
      texture_bgr.rows > 16384) {
    throw std::invalid_argument("Renderer::set_texture: texture must be 8-bit BGR, 1..16384 px");
  }
  if (!m.has_uv) throw std::invalid_argument("Renderer::set_texture: the mesh has no uv");
  impl_->egl.make_current();
  const auto& gl = impl_->gl();
  if (m.texture == 0) gl.GenTextures(1, &m.texture);
  const cv::Mat data = texture_bgr.isContinuous() ? texture_bgr : texture_bgr.clone();
  gl.BindTexture(GL_TEXTURE_2D, m.texture);
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  // Row 0 of the image is v = 0.
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, data.cols, data.rows, 0, GL_BGR, GL_UNSIGNED_BYTE,
                data.data);
  gl.GenerateMipmap(GL_TEXTURE_2D);
  // Mipmaps: a texture seen from afar (markers, the canvas) must not alias.
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  gl.BindTexture(GL_TEXTURE_2D, 0);
}

int Renderer::upload(const TriangleMesh& mesh, const std::vector<Eigen::Vector2d>* uv,
                     const Eigen::Vector3d& rgb, std::uint32_t id, const Eigen::Isometry3d& pose) {
  if (id == 0) throw std::invalid_argument("Renderer::add_mesh: id 0 is the background");
  // Flat shading: every triangle gets its own three vertices with the face normal.
  constexpr int kStride = 8;  // position, normal, uv
  std::vector<float> data;
  data.reserve(mesh.triangles.size() * 3 * kStride);
  const auto n = static_cast<int>(mesh.vertices.size());
  for (const auto& t : mesh.triangles) {
    if (t.minCoeff() < 0 || t.maxCoeff() >= n) {
      throw std::invalid_argument("Renderer::add_mesh: triangle index outside the vertices");
    }
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(t[2])];
    Eigen::Vector3d normal = (b - a).cross(c - a);
    if (normal.norm() > 0.0) normal.normalize();
    for (int corner = 0; corner < 3; ++corner) {
      const auto index = static_cast<std::size_t>(t[corner]);
      const Eigen::Vector3d& v = mesh.vertices[index];
      for (int k = 0; k < 3; ++k)
        data.push_back(static_cast<float>(v[k]));
      for (int k = 0; k < 3; ++k)
        data.push_back(static_cast<float>(normal[k]));
      const Eigen::Vector2d st = uv != nullptr ? (*uv)[index] : Eigen::Vector2d::Zero();
      if (!st.allFinite())
        throw std::invalid_argument("Renderer::add_textured_mesh: uv not finite");
      data.push_back(static_cast<float>(st.x()));
      data.push_back(static_cast<float>(st.y()));
    }
  }
  if (data.empty()) throw std::invalid_argument("Renderer::add_mesh: the mesh has no triangles");
  impl_->egl.make_current();
  const auto& gl = impl_->gl();
  GpuMesh m;
  m.rgb = rgb.cast<float>();
  m.id = id;
  m.pose = pose;
  m.has_uv = uv != nullptr;
  m.vertex_count = static_cast<GLsizei>(data.size() / kStride);
  gl.GenVertexArrays(1, &m.vao);
  gl.BindVertexArray(m.vao);
  gl.GenBuffers(1, &m.vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, m.vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(),
                GL_STATIC_DRAW);
  for (GLuint attribute = 0; attribute < 3; ++attribute) {
    const GLint size = attribute == 2 ? 2 : 3;
    gl.VertexAttribPointer(attribute, size, GL_FLOAT, GL_FALSE, kStride * sizeof(float),
                           reinterpret_cast<const void*>(3 * attribute * sizeof(float)));
    gl.EnableVertexAttribArray(attribute);
  }
  gl.BindVertexArray(0);
  impl_->meshes.push_back(m);
  return static_cast<int>(impl_->meshes.size()) - 1;
}

void Renderer::set_pose(int handle, const Eigen::Isometry3d& pose) {
  if (!pose.matrix().allFinite()) throw std::invalid_argument("Renderer::set_pose: not finite");
  impl_->mesh_at(handle).pose = pose;
}

void Renderer::set_visible(int handle, bool visible) {
  impl_->mesh_at(handle).visible = visible;
}

RenderResult Renderer::render(const Camera& camera) {
  const auto& k = camera.intrinsics;
  if (k.width <= 0 || k.height <= 0 || k.width > 16384 || k.height > 16384) {
    throw std::invalid_argument("Camera.intrinsics: width and height must be in 1..16384");
  }
  if (!(k.fx > 0.0) || !(k.fy > 0.0) || !std::isfinite(k.fx) || !std::isfinite(k.fy) ||
      !std::isfinite(k.cx) || !std::isfinite(k.cy)) {
    throw std::invalid_argument("Camera.intrinsics: fx, fy must be positive and cx, cy finite");
  }
  if (!(camera.near_m > 0.0) || !(camera.far_m > camera.near_m) || !std::isfinite(camera.far_m)) {
    throw std::invalid_argument("Camera: need 0 < near_m < far_m");
  }
  if (!camera.pose.matrix().allFinite()) throw std::invalid_argument("Camera.pose: not finite");
  impl_->egl.make_current();
  const auto& gl = impl_->gl();
  impl_->ensure_framebuffer(k.width, k.height);
  gl.BindFramebuffer(GL_FRAMEBUFFER, impl_->fbo);
  gl.Viewport(0, 0, k.width, k.height);
  const Eigen::Vector3d& bg = impl_->options.background_rgb;
  const GLfloat clear_colour[] = {static_cast<GLfloat>(bg[0]), static_cast<GLfloat>(bg[1]),
                                  static_cast<GLfloat>(bg[2]), 1.0f};
  const GLuint clear_id[] = {0, 0, 0, 0};
  const GLfloat clear_depth = 1.0f;
  gl.ClearBufferfv(GL_COLOR, 0, clear_colour);
  gl.ClearBufferuiv(GL_COLOR, 1, clear_id);
  gl.ClearBufferfv(GL_DEPTH, 0, &clear_depth);

  gl.UseProgram(impl_->program);
  const Eigen::Matrix4f p = projection(camera);
  gl.UniformMatrix4fv(impl_->u_projection, 1, GL_FALSE, p.data());
  gl.Uniform1f(impl_->u_ambient, static_cast<float>(impl_->options.ambient));
  const Eigen::Isometry3d view = camera.pose.inverse();
  for (const auto& m : impl_->meshes) {
    if (!m.visible) continue;
    const Eigen::Matrix4f mv = (view * m.pose).matrix().cast<float>();
    gl.UniformMatrix4fv(impl_->u_model_view, 1, GL_FALSE, mv.data());
    gl.Uniform3fv(impl_->u_rgb, 1, m.rgb.data());
    gl.Uniform1ui(impl_->u_id, m.id);
    gl.Uniform1i(impl_->u_textured, m.texture != 0 ? 1 : 0);
    if (m.texture != 0) {
      gl.ActiveTexture(GL_TEXTURE0);
      gl.BindTexture(GL_TEXTURE_2D, m.texture);
      gl.Uniform1i(impl_->u_image, 0);
    }
    gl.BindVertexArray(m.vao);
    gl.DrawArrays(GL_TRIANGLES, 0, m.vertex_count);
  }
  gl.BindVertexArray(0);

  RenderResult out;
  cv::Mat bgra(k.height, k.width, CV_8UC4);
  cv::Mat ids(k.height, k.width, CV_32SC1);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.ReadPixels(0, 0, k.width, k.height, GL_BGRA, GL_UNSIGNED_BYTE, bgra.data);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT1);
  gl.ReadPixels(0, 0, k.width, k.height, GL_RED_INTEGER, GL_UNSIGNED_INT, ids.data);
  const GLenum error = gl.GetError();
  if (error != GL_NO_ERROR) {
    throw RendererUnavailable("renderer: OpenGL error " + std::to_string(error) + " while drawing");
  }
  // GL rows run bottom-up.
  cv::Mat bgr;
  cv::cvtColor(bgra, bgr, cv::COLOR_BGRA2BGR);
  cv::flip(bgr, out.bgr, 0);
  cv::flip(ids, out.ids, 0);
  return out;
}

}  // namespace easel::sim
