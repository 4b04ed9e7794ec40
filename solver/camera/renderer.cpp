#include "renderer.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <cmath>
#include <map>
#include <mutex>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "marker_visibility.hpp"
#include "vpsc/errors.hpp"

namespace vpsc::camera {

namespace {

// World-space lighting: a headlight at the camera (so what the camera faces is lit) and a sky light from
// above (so the faces of a box differ), over an ambient term. Marker plates are lit less strongly so their
// black and white stay black and white.
constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_model;
uniform mat3 u_normal;
uniform mat4 u_view_projection;
out vec3 v_position_W;
out vec3 v_normal_W;
out vec2 v_uv;
void main() {
  vec4 p = u_model * vec4(a_position, 1.0);
  v_position_W = p.xyz;
  v_normal_W = u_normal * a_normal;
  v_uv = a_uv;
  gl_Position = u_view_projection * p;
}
)";

constexpr const char* kFragmentShader = R"(#version 330 core
in vec3 v_position_W;
in vec3 v_normal_W;
in vec2 v_uv;
uniform vec3 u_colour;
uniform vec3 u_camera_W;
uniform bool u_textured;
uniform sampler2D u_texture;
out vec4 o_colour;
void main() {
  vec3 to_camera = normalize(u_camera_W - v_position_W);
  vec3 n = normalize(v_normal_W);
  if (dot(n, to_camera) < 0.0) n = -n;
  float head = max(dot(n, to_camera), 0.0);
  float sky = max(dot(n, normalize(vec3(0.3, 0.2, 1.0))), 0.0);
  if (u_textured) {
    o_colour = vec4(texture(u_texture, v_uv).rgb * (0.6 + 0.4 * head), 1.0);
  } else {
    o_colour = vec4(u_colour * (0.25 + 0.55 * head + 0.3 * sky), 1.0);
  }
}
)";

struct Vertex {
  float p[3];
  float n[3];
  float uv[2];
};

void push(std::vector<Vertex>& v, const Eigen::Vector3d& p, const Eigen::Vector3d& n, double u = 0,
          double w = 0) {
  v.push_back({{float(p.x()), float(p.y()), float(p.z())},
               {float(n.x()), float(n.y()), float(n.z())},
               {float(u), float(w)}});
}

/// The cube [-1, 1]^3, flat faces.
std::vector<Vertex> unitBox() {
  std::vector<Vertex> v;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = sign;
      const Eigen::Vector3d a = Eigen::Vector3d::Unit((axis + 1) % 3),
                            b = Eigen::Vector3d::Unit((axis + 2) % 3);
      const Eigen::Vector3d c[4] = {n - a - b, n + a - b, n + a + b, n - a + b};
      for (int i : {0, 1, 2, 0, 2, 3}) push(v, c[i], n);
    }
  }
  return v;
}

/// The unit sphere, smooth.
std::vector<Vertex> unitSphere(int stacks, int slices) {
  std::vector<Vertex> v;
  auto at = [&](int i, int j) {
    const double th = M_PI * i / stacks, ph = 2 * M_PI * j / slices;
    return Eigen::Vector3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
  };
  for (int i = 0; i < stacks; ++i) {
    for (int j = 0; j < slices; ++j) {
      const Eigen::Vector3d a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      for (const Eigen::Vector3d* p : {&a, &b, &c, &a, &c, &d}) push(v, *p, *p);
    }
  }
  return v;
}

/// The cylinder of radius 1 along z from -1 to 1, smooth sides, flat caps.
std::vector<Vertex> unitCylinder(int slices) {
  std::vector<Vertex> v;
  for (int j = 0; j < slices; ++j) {
    const double p0 = 2 * M_PI * j / slices, p1 = 2 * M_PI * (j + 1) / slices;
    const Eigen::Vector3d r0(std::cos(p0), std::sin(p0), 0), r1(std::cos(p1), std::sin(p1), 0);
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d a = r0 - z, b = r1 - z, c = r1 + z, d = r0 + z;
    push(v, a, r0), push(v, b, r1), push(v, c, r1), push(v, a, r0), push(v, c, r1), push(v, d, r0);
    push(v, z, z), push(v, d, z), push(v, c, z);
    push(v, -z, -z), push(v, b, -z), push(v, a, -z);
  }
  return v;
}

/// The square [-1, 1]^2 at z = 0 facing +z, texture v down (image rows) as marker y goes up.
std::vector<Vertex> unitQuad() {
  std::vector<Vertex> v;
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d c[4] = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  const double uv[4][2] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  for (int i : {0, 1, 2, 0, 2, 3}) push(v, c[i], n, uv[i][0], uv[i][1]);
  return v;
}

struct Mesh {
  GLuint vao = 0, vbo = 0;
  GLsizei count = 0;
};

Mesh upload(const std::vector<Vertex>& vertices) {
  Mesh m;
  glGenVertexArrays(1, &m.vao);
  glBindVertexArray(m.vao);
  glGenBuffers(1, &m.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(Vertex)), vertices.data(),
               GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<void*>(offsetof(Vertex, p)));
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<void*>(offsetof(Vertex, n)));
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                        reinterpret_cast<void*>(offsetof(Vertex, uv)));
  for (GLuint i = 0; i < 3; ++i) glEnableVertexAttribArray(i);
  m.count = GLsizei(vertices.size());
  return m;
}

GLuint compile(GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw RenderError(std::string("renderer: shader does not compile: ") + log);
  }
  return s;
}

const char* eglErrorName(EGLint e) {
  switch (e) {
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    default:
      return "EGL error";
  }
}

Eigen::Vector3f objectColour(const Shape& shape, size_t index) {
  static const Eigen::Vector3f palette[] = {{0.80f, 0.62f, 0.38f}, {0.45f, 0.62f, 0.80f},
                                            {0.55f, 0.75f, 0.50f}, {0.85f, 0.80f, 0.45f},
                                            {0.70f, 0.55f, 0.75f}, {0.50f, 0.72f, 0.72f}};
  if (shape.name.find("table") != std::string::npos) return {0.55f, 0.42f, 0.30f};
  return palette[index % (sizeof palette / sizeof palette[0])];
}

}  // namespace

struct SceneRenderer::Gl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  GLuint program = 0;
  GLint u_model = -1, u_normal = -1, u_view_projection = -1, u_colour = -1, u_camera = -1, u_textured = -1;
  Mesh box, sphere, cylinder, quad;
  GLuint fbo_ms = 0, colour_ms_rb = 0, depth_ms_rb = 0;  ///< multisampled target (samples > 1)
  GLuint fbo = 0, colour_rb = 0, depth_rb = 0;           ///< resolved target, read back
  std::map<int, GLuint> marker_textures;                 ///< per marker id
  cv::Mat bgra;  ///< read back as BGRA and converted: ~15% faster per frame on llvmpipe than GL_BGR
  double plate_half_m = 0.0;  ///< half side of a marker's printed plate (with quiet zone)

  ~Gl() {
    if (display == EGL_NO_DISPLAY) return;
    if (context != EGL_NO_CONTEXT) {
      if (eglGetCurrentContext() == context) {
        eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      }
      eglDestroyContext(display, context);
    }
    releaseDisplay();
  }

  // Every renderer of the process shares the one surfaceless display (EGL returns the same handle), and
  // eglTerminate would end the others' contexts: the last renderer terminates it.
  static std::mutex& displayMutex() {
    static std::mutex m;
    return m;
  }
  static int& displayUsers() {
    static int n = 0;
    return n;
  }
  void releaseDisplay() {
    std::lock_guard<std::mutex> lock(displayMutex());
    if (--displayUsers() == 0) eglTerminate(display);
    display = EGL_NO_DISPLAY;
  }

  /// Makes the context current on the calling thread (a renderer may be made on one thread and used on
  /// another, one at a time).
  void makeCurrent() {
    if (eglGetCurrentContext() == context) return;
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
      throw RenderError(std::string("renderer: cannot make the OpenGL context current (") +
                        eglErrorName(eglGetError()) + "); is it current on another thread?");
    }
  }

  void draw(const Mesh& mesh, const Eigen::Affine3d& model, const Eigen::Vector3f& colour) {
    const Eigen::Matrix4f m = model.matrix().cast<float>();
    const Eigen::Matrix3f n = model.linear().inverse().transpose().cast<float>();
    glUniformMatrix4fv(u_model, 1, GL_FALSE, m.data());
    glUniformMatrix3fv(u_normal, 1, GL_FALSE, n.data());
    glUniform3fv(u_colour, 1, colour.data());
    glBindVertexArray(mesh.vao);
    glDrawArrays(GL_TRIANGLES, 0, mesh.count);
  }

  void drawCapsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r,
                   const Eigen::Vector3f& colour) {
    const Eigen::Vector3d axis = b - a;
    const double length = axis.norm();
    for (const Eigen::Vector3d* end : {&a, &b}) {
      Eigen::Affine3d X = Eigen::Affine3d::Identity();
      X.translate(*end).scale(r);
      draw(sphere, X, colour);
    }
    if (length < 1e-9) return;
    Eigen::Affine3d X = Eigen::Affine3d::Identity();
    X.translate(0.5 * (a + b));
    X.rotate(Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis / length));
    X.scale(Eigen::Vector3d(r, r, 0.5 * length));
    draw(cylinder, X, colour);
  }
};

SceneRenderer::SceneRenderer(const RobotPair& pair, const Scene& scene, const RenderOptions& options)
    : gl_(std::make_unique<Gl>()),
      pair_(pair),
      scene_(scene),
      options_(options),
      intrinsics_(intrinsicsForImage(pair.camera_intrinsics, options.width_px, options.height_px,
                                     "renderer image size")) {
  if (options.samples < 1 || options.samples > 8) {
    throw ConfigError("renderer samples: expected 1 (no anti-aliasing) to 8, got " +
                      std::to_string(options.samples));
  }
  if (!(options.near_m > 0.0 && options.far_m > options.near_m)) {
    throw ConfigError("renderer clip planes: expected 0 < near_m < far_m");
  }
  Gl& g = *gl_;
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  // Surfaceless: no window system, no GPU needed (Mesa's llvmpipe renders into our framebuffer objects).
  if (get_platform_display) {
    g.display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  }
  if (g.display == EGL_NO_DISPLAY) g.display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
  EGLint major = 0, minor = 0;
  std::unique_lock<std::mutex> display_lock(Gl::displayMutex());
  if (g.display == EGL_NO_DISPLAY || !eglInitialize(g.display, &major, &minor)) {
    g.display = EGL_NO_DISPLAY;
    throw RenderError(std::string("renderer: no EGL display (") + eglErrorName(eglGetError()) +
                      "); headless rendering needs Mesa's EGL and drivers: the Debian packages libegl-mesa0 "
                      "and libgl1-mesa-dri (launch-scripts/setup.sh installs them)");
  }
  ++Gl::displayUsers();
  display_lock.unlock();
  if (!eglBindAPI(EGL_OPENGL_API)) throw RenderError("renderer: EGL cannot bind desktop OpenGL");
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                       3,
                                       EGL_CONTEXT_MINOR_VERSION,
                                       3,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                       EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                       EGL_NONE};
  g.context = eglCreateContext(g.display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, context_attributes);
  if (g.context == EGL_NO_CONTEXT || !eglMakeCurrent(g.display, EGL_NO_SURFACE, EGL_NO_SURFACE, g.context)) {
    throw RenderError(std::string("renderer: no OpenGL 3.3 core context without a surface (") +
                      eglErrorName(eglGetError()) + ")");
  }
  const GLubyte* name = glGetString(GL_RENDERER);
  gl_renderer_ = name ? reinterpret_cast<const char*>(name) : "unknown";

  g.program = glCreateProgram();
  glAttachShader(g.program, compile(GL_VERTEX_SHADER, kVertexShader));
  glAttachShader(g.program, compile(GL_FRAGMENT_SHADER, kFragmentShader));
  glLinkProgram(g.program);
  GLint linked = 0;
  glGetProgramiv(g.program, GL_LINK_STATUS, &linked);
  if (!linked) throw RenderError("renderer: shader program does not link");
  glUseProgram(g.program);
  g.u_model = glGetUniformLocation(g.program, "u_model");
  g.u_normal = glGetUniformLocation(g.program, "u_normal");
  g.u_view_projection = glGetUniformLocation(g.program, "u_view_projection");
  g.u_colour = glGetUniformLocation(g.program, "u_colour");
  g.u_camera = glGetUniformLocation(g.program, "u_camera_W");
  g.u_textured = glGetUniformLocation(g.program, "u_textured");
  glUniform1i(glGetUniformLocation(g.program, "u_texture"), 0);

  g.box = upload(unitBox());
  g.sphere = upload(unitSphere(12, 20));
  g.cylinder = upload(unitCylinder(24));
  g.quad = upload(unitQuad());

  const int w = options.width_px, h = options.height_px;
  auto renderbuffer = [&](GLenum format, int samples) {
    GLuint rb = 0;
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    if (samples > 1) {
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, w, h);
    } else {
      glRenderbufferStorage(GL_RENDERBUFFER, format, w, h);
    }
    return rb;
  };
  auto framebuffer = [&](GLuint colour, GLuint depth) {
    GLuint fb = 0;
    glGenFramebuffers(1, &fb);
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
    if (depth) glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw RenderError("renderer: framebuffer incomplete for " + std::to_string(w) + "x" +
                        std::to_string(h));
    }
    return fb;
  };
  g.colour_rb = renderbuffer(GL_RGBA8, 1);
  if (options.samples > 1) {
    g.fbo = framebuffer(g.colour_rb, 0);
    g.colour_ms_rb = renderbuffer(GL_RGBA8, options.samples);
    g.depth_ms_rb = renderbuffer(GL_DEPTH_COMPONENT24, options.samples);
    g.fbo_ms = framebuffer(g.colour_ms_rb, g.depth_ms_rb);
  } else {
    g.depth_rb = renderbuffer(GL_DEPTH_COMPONENT24, 1);
    g.fbo = framebuffer(g.colour_rb, g.depth_rb);
  }

  // Marker textures: OpenCV draws each marker (black border of one module included); a white quiet zone of
  // one module goes around it, as printed markers have.
  if (!pair.markers.placements.empty()) {
    int dictionary_id = 0;
    try {
      dictionary_id = dictionaryId(pair.markers.dictionary);
    } catch (const ConfigError& e) {
      throw ConfigError(pair.file + ": manipulator.markers.dictionary: " + e.what());
    }
    const cv::Ptr<cv::aruco::Dictionary> dictionary = cv::aruco::getPredefinedDictionary(dictionary_id);
    const int modules = dictionary->markerSize + 2;  // data bits + the black border
    const int px_per_module = 16;
    g.plate_half_m = 0.5 * pair.markers.side_m * (modules + 2) / modules;
    for (const MarkerPlacement& p : pair.markers.placements) {
      if (p.id >= dictionary->bytesList.rows) {
        throw ConfigError(pair.file + ": manipulator.markers: id " + std::to_string(p.id) + " is not in " +
                          pair.markers.dictionary + " (ids 0.." +
                          std::to_string(dictionary->bytesList.rows - 1) + ")");
      }
      cv::Mat marker, plate, rgb;
      cv::aruco::drawMarker(dictionary, p.id, modules * px_per_module, marker, 1);
      cv::copyMakeBorder(marker, plate, px_per_module, px_per_module, px_per_module, px_per_module,
                         cv::BORDER_CONSTANT, cv::Scalar(255));
      cv::cvtColor(plate, rgb, cv::COLOR_GRAY2RGB);
      GLuint tex = 0;
      glGenTextures(1, &tex);
      glBindTexture(GL_TEXTURE_2D, tex);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, rgb.cols, rgb.rows, 0, GL_RGB, GL_UNSIGNED_BYTE, rgb.data);
      glGenerateMipmap(GL_TEXTURE_2D);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      g.marker_textures[p.id] = tex;
    }
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glViewport(0, 0, w, h);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  eglMakeCurrent(g.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);  // render() takes it
}

SceneRenderer::~SceneRenderer() = default;

void SceneRenderer::renderArmCamera(const DualArmKinematics& kin, cv::Mat& image) {
  render(kin, kin.p_W_camera, kin.R_W_camera, true, image);
}

void SceneRenderer::render(const DualArmKinematics& kin, const Eigen::Vector3d& p_W_camera,
                           const Eigen::Matrix3d& R_W_camera, bool include_camera_arm, cv::Mat& image) {
  Gl& g = *gl_;
  g.makeCurrent();
  const int w = options_.width_px, h = options_.height_px;
  // Clip coordinates straight from the optical frame (x right, y down, z forward, w = z): pixel column u
  // (centre at integer u, OpenCV) lands at window x = u + 0.5, and image row v at window y = v + 0.5, so the
  // rows read back come top row first, as images are stored.
  const double f = intrinsics_.focalLengthPx(), cx = 0.5 * w, cy = 0.5 * h;
  const double n = options_.near_m, fa = options_.far_m;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2 * f / w;
  P(0, 2) = 2 * (cx + 0.5) / w - 1;
  P(1, 1) = 2 * f / h;
  P(1, 2) = 2 * (cy + 0.5) / h - 1;
  P(2, 2) = (fa + n) / (fa - n);
  P(2, 3) = -2 * fa * n / (fa - n);
  P(3, 2) = 1;
  Eigen::Matrix4d X_C_W = Eigen::Matrix4d::Identity();
  X_C_W.topLeftCorner<3, 3>() = R_W_camera.transpose();
  X_C_W.topRightCorner<3, 1>() = -R_W_camera.transpose() * p_W_camera;
  const Eigen::Matrix4f view_projection = (P * X_C_W).cast<float>();
  const Eigen::Vector3f camera = p_W_camera.cast<float>();

  glBindFramebuffer(GL_FRAMEBUFFER, options_.samples > 1 ? g.fbo_ms : g.fbo);
  glClearColor(0.78f, 0.82f, 0.86f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(g.program);
  glUniformMatrix4fv(g.u_view_projection, 1, GL_FALSE, view_projection.data());
  glUniform3fv(g.u_camera, 1, camera.data());
  glUniform1i(g.u_textured, 0);

  for (size_t i = 0; i < scene_.objects.size(); ++i) {
    const Shape& s = scene_.objects[i];
    Eigen::Affine3d X(s.X_W_shape.matrix());
    switch (s.type) {
      case ShapeType::kBox:
        g.draw(g.box, X * Eigen::Scaling(s.half_extents), objectColour(s, i));
        break;
      case ShapeType::kSphere:
        g.draw(g.sphere, X * Eigen::Scaling(s.radius), objectColour(s, i));
        break;
      case ShapeType::kCylinder:
        g.draw(g.cylinder, X * Eigen::Scaling(s.radius, s.radius, s.half_length), objectColour(s, i));
        break;
    }
  }
  // Arms: the manipulator light grey with its end effector dark (the white marker plates stand out), the
  // camera arm red.
  for (const WorldCapsule& c : kin.capsules) {
    if (c.arm == kCameraArm && !include_camera_arm) continue;
    Eigen::Vector3f colour(0.72f, 0.15f, 0.12f);
    if (c.arm == kManipulator) {
      colour = c.body == kin.tipBody() ? Eigen::Vector3f(0.25f, 0.25f, 0.27f)
                                       : Eigen::Vector3f(0.78f, 0.78f, 0.8f);
    }
    g.drawCapsule(c.a_W, c.b_W, c.radius, colour);
  }
  if (!g.marker_textures.empty()) {
    glUniform1i(g.u_textured, 1);
    glActiveTexture(GL_TEXTURE0);
    for (const MarkerPlacement& p : pair_.markers.placements) {
      Eigen::Affine3d X = Eigen::Affine3d::Identity();
      X.translate(kin.p_W_tip).rotate(kin.R_W_tip);
      X = X * p.X_tip_marker;
      X.translate(Eigen::Vector3d(0, 0, 0.0005));  // half a millimetre proud of the surface it sits on
      X.scale(Eigen::Vector3d(g.plate_half_m, g.plate_half_m, 1.0));
      glBindTexture(GL_TEXTURE_2D, g.marker_textures.at(p.id));
      g.draw(g.quad, X, Eigen::Vector3f::Ones());
    }
    glUniform1i(g.u_textured, 0);
  }
  if (options_.samples > 1) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, g.fbo_ms);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, g.fbo);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, g.fbo);
  g.bgra.create(h, w, CV_8UC4);
  glReadPixels(0, 0, w, h, GL_BGRA, GL_UNSIGNED_BYTE, g.bgra.data);
  cv::cvtColor(g.bgra, image, cv::COLOR_BGRA2BGR);
}

}  // namespace vpsc::camera
