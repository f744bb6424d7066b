// gl.h — the few OpenGL helpers the renderer needs: programs from shaders/, meshes with an
// instance buffer, streaming uploads. Failures (a shader that does not compile) throw
// std::runtime_error with the driver's log and the file name.
#pragma once
#include <glad/gl.h>

#include <cstddef>
#include <string>
#include <vector>

namespace engine {

// Compiles and links shaders/<name>.vert and shaders/<name>.frag (FLOWSTEP_SHADER_DIR).
GLuint load_program(const std::string& name);
GLuint link_program(const std::string& vertex_source, const std::string& fragment_source, const std::string& name);

// One float vertex (or instance) attribute: location, component count, byte offset in its record.
struct Attribute {
  GLuint location;
  GLint components;
  std::size_t offset;
};

// A vertex array with static vertices and indices and an optional per-instance stream buffer.
struct Mesh {
  GLuint vertex_array = 0, vertex_buffer = 0, index_buffer = 0, instance_buffer = 0;
  GLsizei index_count = 0;
};

Mesh make_mesh(const void* vertices, std::size_t vertex_bytes, std::size_t vertex_stride,
               const std::vector<Attribute>& vertex_attributes, const std::vector<unsigned>& indices,
               std::size_t instance_stride = 0, const std::vector<Attribute>& instance_attributes = {});
void destroy_mesh(Mesh& mesh);

// Replaces a stream buffer's contents (orphaning the old storage so the driver never stalls).
void upload_stream(GLenum target, GLuint buffer, const void* data, std::size_t bytes);

GLint uniform(GLuint program, const char* name);  // cached lookups are not worth it at ~20 uniforms

}  // namespace engine
