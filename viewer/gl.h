// hdmc-view: the OpenGL API the viewer's own code uses. libepoxy resolves every entry point
// on first use; gl_loader.cpp checks the context is good enough. (The ImGui OpenGL3 backend
// carries its own loader, which is for the backend only.)
#pragma once

#include <epoxy/gl.h>

#include <string>

namespace hdmc::view {

// Checks the current context is OpenGL >= 3.3. Returns false and sets error otherwise.
bool gl_check_context(std::string& error);

} // namespace hdmc::view
