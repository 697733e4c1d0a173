// Mesh files for the tests of the mesh pre-check (sim/include/refshape/io/limits.h ScanMesh):
// well-formed STL and OBJ of a given size, and hostile files -- COLLADA nested deep
// or instanced many times, binary STL headers that lie about the facet count, a truncated binary
// STL, an unknown format renamed to .stl. Generated, never copied from anywhere.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>

namespace refshape::testing {

// A binary STL header: 80 bytes (starting with `text`, padded with spaces) and the facet count.
inline std::string StlHeader(std::uint32_t facets, const std::string& text = "refshape test mesh") {
  std::string h = text.substr(0, 80);
  h.resize(80, ' ');
  for (int i = 0; i < 4; ++i) h.push_back(static_cast<char>((facets >> (8 * i)) & 0xFFu));
  return h;
}

// One binary STL facet (normal, 3 vertices, 2 attribute bytes): a small triangle at x = i mm, its
// third corner at z = x + 1 mm (so that the facets of a mesh are not all in one plane).
inline std::string StlFacet(std::uint32_t i) {
  const float x = 0.001f * static_cast<float>(i);
  const float v[12] = {0, 0, 1, x, 0, 0, x + 0.001f, 0, 0, x, 0.001f, x + 0.001f};
  std::string f(reinterpret_cast<const char*>(v), sizeof v);
  f.append(2, '\0');
  return f;
}

// A well-formed binary STL of `facets` facets; the header text may begin with "solid", as many
// exporters write it.
inline std::string BinaryStl(std::uint32_t facets,
                             const std::string& header_text = "refshape test mesh") {
  std::string s = StlHeader(facets, header_text);
  for (std::uint32_t i = 0; i < facets; ++i) s += StlFacet(i);
  return s;
}

// A binary STL whose header declares 2^31 + 1 facets in a file of one facet: 84 + 50 n computed in
// 32 bits wraps around to the real size (134 bytes), so assimp took it for binary and read 2^31
// facets from it.
inline std::string StlWithWrappingFacetCount() { return StlHeader(0x80000001u) + StlFacet(0); }

// A binary STL cut short: the header declares `declared` facets, `present` follow.
inline std::string TruncatedBinaryStl(std::uint32_t declared, std::uint32_t present,
                                      const std::string& header_text = "refshape test mesh") {
  std::string s = StlHeader(declared, header_text);
  for (std::uint32_t i = 0; i < present; ++i) s += StlFacet(i);
  return s;
}

// A closed ASCII STL tetrahedron (4 facets), repeated as `solids` solids.
inline std::string AsciiStl(int solids = 1) {
  const char* const tet =
      "solid tet\n"
      "  facet normal 0 0 -1\n    outer loop\n      vertex 0 0 0\n      vertex 0 0.01 0\n      "
      "vertex 0.01 0 0\n"
      "    endloop\n  endfacet\n"
      "  facet normal 0 -1 0\n    outer loop\n      vertex 0 0 0\n      vertex 0.01 0 0\n      "
      "vertex 0 0 0.01\n"
      "    endloop\n  endfacet\n"
      "  facet normal -1 0 0\n    outer loop\n      vertex 0 0 0\n      vertex 0 0 0.01\n      "
      "vertex 0 0.01 0\n"
      "    endloop\n  endfacet\n"
      "  facet normal 0.577 0.577 0.577\n    outer loop\n      vertex 0.01 0 0\n      vertex 0 "
      "0.01 0\n"
      "      vertex 0 0 0.01\n    endloop\n  endfacet\n"
      "endsolid tet\n";
  std::string s;
  for (int i = 0; i < solids; ++i) s += tet;
  return s;
}

// A closed OBJ tetrahedron (10 mm).
inline std::string ObjTetrahedron() {
  return "# tetrahedron\nv 0 0 0\nv 0.01 0 0\nv 0 0.01 0\nv 0 0 0.01\n"
         "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
}

// An OBJ of a tetrahedron's 4 vertices and one face statement of `corners` corners (4 bytes per
// corner: 2 M corners are 8 MB, well inside the size limit).
inline std::string ObjWithCorners(std::size_t corners) {
  std::string s = "v 0 0 0\nv 0.01 0 0\nv 0 0.01 0\nv 0 0 0.01\nf";
  s.reserve(s.size() + 4 * corners + 1);
  for (std::size_t i = 0; i < corners; ++i)
    s += (i % 4 == 0) ? " 1/1" : (i % 4 == 1) ? " 2/2" : (i % 4 == 2) ? " 3/3" : " 4/4";
  return s + "\n";
}

// COLLADA: one triangle grid of side x side vertices, instanced `instances` times by as many
// nodes, and an empty <node> chain `depth` deep (a stack overflow in assimp's recursive reader).
inline std::string Collada(int side, int instances, int depth) {
  std::string pos, idx;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) pos += std::to_string(i) + " " + std::to_string(j) + " 0 ";
  int triangles = 0;
  for (int i = 0; i + 1 < side; ++i)
    for (int j = 0; j + 1 < side; ++j) {
      const int a = i * side + j, b = a + 1, c = a + side, d = c + 1;
      idx += std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + " " +
             std::to_string(b) + " " + std::to_string(d) + " " + std::to_string(c) + " ";
      triangles += 2;
    }
  std::string s =
      "<?xml version=\"1.0\"?><COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" "
      "version=\"1.4.1\"><asset><unit "
      "meter=\"1\"/><up_axis>Z_UP</up_axis></asset><library_geometries>"
      "<geometry id=\"g\"><mesh><source id=\"p\"><float_array id=\"pa\" count=\"" +
      std::to_string(3 * side * side) + "\">" + pos +
      "</float_array><technique_common><accessor source=\"#pa\" count=\"" +
      std::to_string(side * side) +
      "\" stride=\"3\"><param name=\"X\" type=\"float\"/><param name=\"Y\" type=\"float\"/>"
      "<param name=\"Z\" type=\"float\"/></accessor></technique_common></source><vertices id=\"v\">"
      "<input semantic=\"POSITION\" source=\"#p\"/></vertices><triangles count=\"" +
      std::to_string(triangles) + "\"><input semantic=\"VERTEX\" source=\"#v\" offset=\"0\"/><p>" +
      idx +
      "</p></triangles></mesh></geometry></library_geometries><library_visual_scenes><visual_scene "
      "id=\"s\">";
  for (int k = 0; k < instances; ++k)
    s += "<node id=\"n" + std::to_string(k) + "\"><instance_geometry url=\"#g\"/></node>";
  for (int k = 0; k < depth; ++k) s += "<node>";
  for (int k = 0; k < depth; ++k) s += "</node>";
  return s +
         "</visual_scene></library_visual_scenes><scene><instance_visual_scene "
         "url=\"#s\"/></scene></COLLADA>\n";
}

// An ASCII PLY triangle: a format assimp reads, renamed to .stl by the tests.
inline std::string PlyTriangle() {
  return "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
         "float z\n"
         "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 "
         "0\n3 0 1 2\n";
}

}  // namespace refshape::testing
