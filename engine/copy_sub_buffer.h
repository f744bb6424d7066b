// copy_sub_buffer.h — GLX_MESA_copy_sub_buffer: show a rectangle of the back buffer, keep the rest
// of the window as it is. Kept apart because <GL/glx.h> brings Xlib's macros (None, Bool, Status).
#pragma once

namespace engine {

bool copy_sub_buffer_available();  // the current context is GLX and has the extension
// Copies the rectangle (OpenGL window coordinates: origin bottom-left) to the window.
void copy_sub_buffer(int x, int y, int width, int height);

}  // namespace engine
