#pragma once
// The XML section of an E57 file as a small tree (private to the E57 reader). Xerces-C parses it;
// nothing of Xerces leaks out of E57Xml.cpp.

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace travex::perception::e57 {

/// One element of the E57 XML tree: tag (with its namespace prefix, e.g. "nor:normalX"), the
/// E57 node type (attribute `type`: Structure, Vector, CompressedVector, Integer, ScaledInteger,
/// Float, String, Blob), its other attributes and its character data.
struct XmlNode {
  std::string name;
  std::string type;
  std::map<std::string, std::string> attributes;
  std::string text;
  std::vector<XmlNode> children;

  /// The first child called `child_name`, or nullptr.
  [[nodiscard]] const XmlNode* child(std::string_view child_name) const;
  /// An attribute's value, or nullopt.
  [[nodiscard]] std::optional<std::string> attribute(std::string_view key) const;
};

/// Parses the XML section. @throws InvalidInput naming `file` when the XML is malformed.
[[nodiscard]] XmlNode parseXml(const char* data, std::size_t size, const std::string& file);

}  // namespace travex::perception::e57
