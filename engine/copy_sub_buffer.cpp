#include "engine/copy_sub_buffer.h"

#include <GL/glx.h>
#include <GLFW/glfw3.h>

namespace engine {
namespace {

using CopySubBuffer = void (*)(Display*, GLXDrawable, int, int, int, int);

CopySubBuffer lookup() {
  if (!glfwExtensionSupported("GLX_MESA_copy_sub_buffer")) return nullptr;
  return reinterpret_cast<CopySubBuffer>(glfwGetProcAddress("glXCopySubBufferMESA"));
}

}  // namespace

bool copy_sub_buffer_available() { return lookup() != nullptr && glXGetCurrentDisplay() != nullptr; }

void copy_sub_buffer(int x, int y, int width, int height) {
  static const CopySubBuffer copy = lookup();
  if (copy && width > 0 && height > 0) copy(glXGetCurrentDisplay(), glXGetCurrentDrawable(), x, y, width, height);
}

}  // namespace engine
