// hdmc-view: the viewer's GL loader (libepoxy) in its own translation unit.

#include "gl.h"

namespace hdmc::view {

bool gl_check_context(std::string& error) {
    int version = epoxy_gl_version(); // 10 * major + minor, from the current context
    if (version < 33) {
        const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
        error = std::string("OpenGL 3.3 is needed, the context offers ") + (v ? v : "nothing");
        return false;
    }
    return true;
}

} // namespace hdmc::view
