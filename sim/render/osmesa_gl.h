#pragma once
/// The GL 4.5 core entry points the OSMesa renderer uses, loaded through OSMesaGetProcAddress
/// (no GLEW, no libGL). Included only by sim/render/osmesa_*.cc.
#include <GL/glcorearb.h>

#include <stdexcept>
#include <string>

// glcorearb.h already declares the GL types; skip GL/gl.h, whose prototypes we do not use.
#ifndef __gl_h_
#define __gl_h_
#endif
#ifndef GLAPIENTRY
#define GLAPIENTRY
#endif
#include <GL/osmesa.h>

namespace rover::sim::gl {

#define ROVER_GL_FUNCTIONS(F)                                                      \
  F(PFNGLGETSTRINGPROC, GetString)                                                 \
  F(PFNGLGETINTEGERVPROC, GetIntegerv)                                             \
  F(PFNGLGETERRORPROC, GetError)                                                   \
  F(PFNGLENABLEPROC, Enable)                                                       \
  F(PFNGLDISABLEPROC, Disable)                                                     \
  F(PFNGLVIEWPORTPROC, Viewport)                                                   \
  F(PFNGLCLEARPROC, Clear)                                                         \
  F(PFNGLCLEARCOLORPROC, ClearColor)                                               \
  F(PFNGLCLEARDEPTHPROC, ClearDepth)                                               \
  F(PFNGLCLEARBUFFERFVPROC, ClearBufferfv)                                         \
  F(PFNGLCLIPCONTROLPROC, ClipControl)                                             \
  F(PFNGLDEPTHFUNCPROC, DepthFunc)                                                 \
  F(PFNGLDEPTHMASKPROC, DepthMask)                                                 \
  F(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                                         \
  F(PFNGLCULLFACEPROC, CullFace)                                                   \
  F(PFNGLFINISHPROC, Finish)                                                       \
  F(PFNGLPIXELSTOREIPROC, PixelStorei)                                             \
  F(PFNGLREADPIXELSPROC, ReadPixels)                                               \
  F(PFNGLREADBUFFERPROC, ReadBuffer)                                               \
  F(PFNGLDRAWBUFFERSPROC, DrawBuffers)                                             \
  F(PFNGLDRAWBUFFERPROC, DrawBuffer)                                               \
  F(PFNGLGENTEXTURESPROC, GenTextures)                                             \
  F(PFNGLDELETETEXTURESPROC, DeleteTextures)                                       \
  F(PFNGLBINDTEXTUREPROC, BindTexture)                                             \
  F(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                         \
  F(PFNGLTEXIMAGE2DPROC, TexImage2D)                                               \
  F(PFNGLTEXPARAMETERIPROC, TexParameteri)                                         \
  F(PFNGLTEXPARAMETERFVPROC, TexParameterfv)                                       \
  F(PFNGLGENERATEMIPMAPPROC, GenerateMipmap)                                       \
  F(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                                     \
  F(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                               \
  F(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                     \
  F(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)                           \
  F(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                     \
  F(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                       \
  F(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                                   \
  F(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                             \
  F(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                                   \
  F(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                             \
  F(PFNGLGENBUFFERSPROC, GenBuffers)                                               \
  F(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                         \
  F(PFNGLBINDBUFFERPROC, BindBuffer)                                               \
  F(PFNGLBUFFERDATAPROC, BufferData)                                               \
  F(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                     \
  F(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                               \
  F(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                     \
  F(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                     \
  F(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                             \
  F(PFNGLVERTEXATTRIBIPOINTERPROC, VertexAttribIPointer)                           \
  F(PFNGLVERTEXATTRIBDIVISORPROC, VertexAttribDivisor)                             \
  F(PFNGLCREATESHADERPROC, CreateShader)                                           \
  F(PFNGLSHADERSOURCEPROC, ShaderSource)                                           \
  F(PFNGLCOMPILESHADERPROC, CompileShader)                                         \
  F(PFNGLGETSHADERIVPROC, GetShaderiv)                                             \
  F(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                                   \
  F(PFNGLDELETESHADERPROC, DeleteShader)                                           \
  F(PFNGLCREATEPROGRAMPROC, CreateProgram)                                         \
  F(PFNGLATTACHSHADERPROC, AttachShader)                                           \
  F(PFNGLLINKPROGRAMPROC, LinkProgram)                                             \
  F(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                           \
  F(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                                 \
  F(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                         \
  F(PFNGLUSEPROGRAMPROC, UseProgram)                                               \
  F(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                               \
  F(PFNGLUNIFORM1IPROC, Uniform1i)                                                 \
  F(PFNGLUNIFORM1FPROC, Uniform1f)                                                 \
  F(PFNGLUNIFORM2FPROC, Uniform2f)                                                 \
  F(PFNGLUNIFORM2IPROC, Uniform2i)                                                 \
  F(PFNGLUNIFORM3FPROC, Uniform3f)                                                 \
  F(PFNGLUNIFORM4FPROC, Uniform4f)                                                 \
  F(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)                                   \
  F(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                                   \
  F(PFNGLDRAWARRAYSPROC, DrawArrays)                                               \
  F(PFNGLDRAWELEMENTSINSTANCEDBASEINSTANCEPROC, DrawElementsInstancedBaseInstance) \
  F(PFNGLMULTIDRAWELEMENTSPROC, MultiDrawElements)                                 \
  F(PFNGLGENQUERIESPROC, GenQueries)                                               \
  F(PFNGLBEGINQUERYPROC, BeginQuery)                                               \
  F(PFNGLENDQUERYPROC, EndQuery)                                                   \
  F(PFNGLGETQUERYOBJECTUI64VPROC, GetQueryObjectui64v)

/// The loaded entry points: gl::Api api; api.Clear(GL_COLOR_BUFFER_BIT).
struct Api {
#define ROVER_GL_MEMBER(type, name) type name{nullptr};
  ROVER_GL_FUNCTIONS(ROVER_GL_MEMBER)
#undef ROVER_GL_MEMBER

  /// Loads every entry point from the current OSMesa context.
  /// @throws std::runtime_error naming the first missing function.
  void Load() {
#define ROVER_GL_LOAD(type, name)                                  \
  name = reinterpret_cast<type>(OSMesaGetProcAddress("gl" #name)); \
  if (name == nullptr)                                             \
    throw std::runtime_error("OSMesa: the GL context lacks gl" #name " (need GL 4.5 core)");
    ROVER_GL_FUNCTIONS(ROVER_GL_LOAD)
#undef ROVER_GL_LOAD
  }
};

}  // namespace rover::sim::gl
