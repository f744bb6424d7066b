#include "engine/gl.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace engine {
namespace {

std::string read_shader(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open shader");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

GLuint compile(GLenum stage, const std::string& source, const std::string& name) {
  const GLuint shader = glCreateShader(stage);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    throw std::runtime_error(name + ": shader does not compile: " + log);
  }
  return shader;
}

void enable_attributes(const std::vector<Attribute>& attributes, std::size_t stride, GLuint divisor) {
  for (const Attribute& a : attributes) {
    glEnableVertexAttribArray(a.location);
    glVertexAttribPointer(a.location, a.components, GL_FLOAT, GL_FALSE, static_cast<GLsizei>(stride),
                          reinterpret_cast<const void*>(a.offset));
    glVertexAttribDivisor(a.location, divisor);
  }
}

}  // namespace

GLuint link_program(const std::string& vertex_source, const std::string& fragment_source, const std::string& name) {
  const GLuint vs = compile(GL_VERTEX_SHADER, vertex_source, name + ".vert");
  const GLuint fs = compile(GL_FRAGMENT_SHADER, fragment_source, name + ".frag");
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    glDeleteProgram(program);
    throw std::runtime_error(name + ": program does not link: " + log);
  }
  return program;
}

GLuint load_program(const std::string& name) {
  const std::string base = std::string(FLOWSTEP_SHADER_DIR) + "/" + name;
  return link_program(read_shader(base + ".vert"), read_shader(base + ".frag"), base);
}

Mesh make_mesh(const void* vertices, std::size_t vertex_bytes, std::size_t vertex_stride,
               const std::vector<Attribute>& vertex_attributes, const std::vector<unsigned>& indices,
               std::size_t instance_stride, const std::vector<Attribute>& instance_attributes) {
  Mesh mesh;
  glGenVertexArrays(1, &mesh.vertex_array);
  glBindVertexArray(mesh.vertex_array);
  glGenBuffers(1, &mesh.vertex_buffer);
  glBindBuffer(GL_ARRAY_BUFFER, mesh.vertex_buffer);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertex_bytes), vertices,
               instance_stride ? GL_STATIC_DRAW : GL_STREAM_DRAW);
  enable_attributes(vertex_attributes, vertex_stride, 0);
  if (!indices.empty()) {
    glGenBuffers(1, &mesh.index_buffer);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh.index_buffer);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(unsigned)), indices.data(),
                 GL_STATIC_DRAW);
    mesh.index_count = static_cast<GLsizei>(indices.size());
  }
  if (instance_stride) {
    glGenBuffers(1, &mesh.instance_buffer);
    glBindBuffer(GL_ARRAY_BUFFER, mesh.instance_buffer);
    enable_attributes(instance_attributes, instance_stride, 1);
  }
  glBindVertexArray(0);
  return mesh;
}

void destroy_mesh(Mesh& mesh) {
  glDeleteBuffers(1, &mesh.vertex_buffer);
  glDeleteBuffers(1, &mesh.index_buffer);
  glDeleteBuffers(1, &mesh.instance_buffer);
  glDeleteVertexArrays(1, &mesh.vertex_array);
  mesh = {};
}

void upload_stream(GLenum target, GLuint buffer, const void* data, std::size_t bytes) {
  glBindBuffer(target, buffer);
  glBufferData(target, static_cast<GLsizeiptr>(bytes), nullptr, GL_STREAM_DRAW);
  if (bytes) glBufferSubData(target, 0, static_cast<GLsizeiptr>(bytes), data);
}

GLint uniform(GLuint program, const char* name) { return glGetUniformLocation(program, name); }

}  // namespace engine
