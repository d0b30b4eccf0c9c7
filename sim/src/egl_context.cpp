#include "egl_context.hpp"

#include <dlfcn.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "easel/sim/renderer.hpp"

namespace easel::sim::detail {
namespace {

constexpr const char* kInstallHint =
    "install the Debian packages libegl1, libegl-mesa0 and libgl1-mesa-dri (Mesa's EGL and "
    "llvmpipe/GPU drivers)";

std::string hex(EGLint code) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04x", static_cast<unsigned>(code));
  return buf;
}

template <typename F>
F symbol(void* library, const char* name) {
  // dlsym returns an object pointer; POSIX guarantees it converts to a function pointer.
  return reinterpret_cast<F>(dlsym(library, name));
}

// $EASEL_EGL_LIBRARY names another EGL library (a vendor's libEGL outside the loader's path);
// pointed at a file that does not exist it makes the renderer genuinely unavailable, which is how
// the tests check that everything without GL still works.
std::string egl_library_name() {
  const char* override_name = std::getenv("EASEL_EGL_LIBRARY");
  return override_name != nullptr && *override_name != '\0' ? override_name : "libEGL.so.1";
}

}  // namespace

EglContext::EglContext() {
  const std::string library_name = egl_library_name();
  library_ = dlopen(library_name.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (library_ == nullptr) {
    const char* why = dlerror();
    throw RendererUnavailable("renderer: cannot load " + library_name + " (" +
                              (why != nullptr ? why : "not found") + "); " + kInstallHint);
  }
  auto fail = [&](const std::string& what) -> RendererUnavailable {
    if (display_ != EGL_NO_DISPLAY && terminate_ != nullptr) terminate_(display_);
    display_ = EGL_NO_DISPLAY;
    dlclose(library_);
    library_ = nullptr;
    return RendererUnavailable("renderer: " + what + "; " + kInstallHint);
  };
  const auto get_proc = symbol<PFNEGLGETPROCADDRESSPROC>(library_, "eglGetProcAddress");
  const auto get_error = symbol<PFNEGLGETERRORPROC>(library_, "eglGetError");
  const auto initialize = symbol<PFNEGLINITIALIZEPROC>(library_, "eglInitialize");
  const auto bind_api = symbol<PFNEGLBINDAPIPROC>(library_, "eglBindAPI");
  const auto choose_config = symbol<PFNEGLCHOOSECONFIGPROC>(library_, "eglChooseConfig");
  const auto create_context = symbol<PFNEGLCREATECONTEXTPROC>(library_, "eglCreateContext");
  const auto query_string = symbol<PFNEGLQUERYSTRINGPROC>(library_, "eglQueryString");
  make_current_ = symbol<PFNEGLMAKECURRENTPROC>(library_, "eglMakeCurrent");
  destroy_context_ = symbol<PFNEGLDESTROYCONTEXTPROC>(library_, "eglDestroyContext");
  terminate_ = symbol<PFNEGLTERMINATEPROC>(library_, "eglTerminate");
  if (!get_proc || !get_error || !initialize || !bind_api || !choose_config || !create_context ||
      !query_string || !make_current_ || !destroy_context_ || !terminate_) {
    throw fail(library_name + " lacks EGL 1.4 entry points");
  }
  const auto platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(get_proc("eglGetPlatformDisplayEXT"));
  if (platform_display == nullptr) throw fail("EGL has no eglGetPlatformDisplayEXT");

  // Headless first: Mesa's surfaceless platform (llvmpipe or the GPU's driver), then any EGL
  // device (e.g. NVIDIA's driver, which has no surfaceless platform).
  EGLint major = 0;
  EGLint minor = 0;
  display_ = platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display_ != EGL_NO_DISPLAY && initialize(display_, &major, &minor) == EGL_TRUE) {
    platform_ = "surfaceless Mesa platform";
  } else {
    display_ = EGL_NO_DISPLAY;
    const auto query_devices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(get_proc("eglQueryDevicesEXT"));
    EGLint count = 0;
    if (query_devices != nullptr && query_devices(0, nullptr, &count) == EGL_TRUE && count > 0) {
      std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
      query_devices(count, devices.data(), &count);
      for (EGLint i = 0; i < count && display_ == EGL_NO_DISPLAY; ++i) {
        EGLDisplay d = platform_display(EGL_PLATFORM_DEVICE_EXT,
                                        devices[static_cast<std::size_t>(i)], nullptr);
        if (d != EGL_NO_DISPLAY && initialize(d, &major, &minor) == EGL_TRUE) {
          display_ = d;
          platform_ = "EGL device " + std::to_string(i);
        }
      }
    }
    if (display_ == EGL_NO_DISPLAY) {
      throw fail("EGL found neither a surfaceless Mesa display nor an EGL device (error " +
                 hex(get_error()) + ")");
    }
  }
  const char* extensions = query_string(display_, EGL_EXTENSIONS);
  if (extensions == nullptr ||
      std::string(extensions).find("EGL_KHR_surfaceless_context") == std::string::npos) {
    throw fail("the EGL display (" + platform_ + ") lacks EGL_KHR_surfaceless_context");
  }
  if (bind_api(EGL_OPENGL_API) != EGL_TRUE) throw fail("EGL cannot bind desktop OpenGL");
  // The default surface type is a window, which a surfaceless display never offers.
  const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_DONT_CARE, EGL_RENDERABLE_TYPE,
                                      EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  if (choose_config(display_, config_attributes, &config, 1, &configs) != EGL_TRUE || configs < 1) {
    throw fail("EGL has no OpenGL-renderable config (error " + hex(get_error()) + ")");
  }
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                       3,
                                       EGL_CONTEXT_MINOR_VERSION,
                                       3,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                       EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                       EGL_NONE};
  context_ = create_context(display_, config, EGL_NO_CONTEXT, context_attributes);
  if (context_ == EGL_NO_CONTEXT) {
    throw fail("EGL cannot create an OpenGL 3.3 core context (error " + hex(get_error()) + ")");
  }
  if (make_current_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
    destroy_context_(display_, context_);
    context_ = EGL_NO_CONTEXT;
    throw fail("eglMakeCurrent failed (error " + hex(get_error()) + ")");
  }
  bool complete = true;
  std::string missing;
#define EASEL_GL_LOAD(type, name)                          \
  gl_.name = reinterpret_cast<type>(get_proc("gl" #name)); \
  if (gl_.name == nullptr) {                               \
    complete = false;                                      \
    missing += " gl" #name;                                \
  }
  EASEL_GL_FUNCTIONS(EASEL_GL_LOAD)
#undef EASEL_GL_LOAD
  if (!complete) {
    make_current_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    destroy_context_(display_, context_);
    context_ = EGL_NO_CONTEXT;
    throw fail("the OpenGL driver lacks" + missing);
  }
}

EglContext::~EglContext() {
  if (library_ == nullptr) return;
  if (context_ != EGL_NO_CONTEXT) {
    make_current_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    destroy_context_(display_, context_);
  }
  // eglTerminate is left out on purpose: the display is process-wide and shared by every
  // EglContext; terminating it would pull the rug from under another live renderer.
  // The library stays loaded for the same reason (Mesa's drivers do not survive dlclose well).
}

void EglContext::make_current() const {
  if (make_current_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
    throw RendererUnavailable("renderer: eglMakeCurrent failed");
  }
}

}  // namespace easel::sim::detail
