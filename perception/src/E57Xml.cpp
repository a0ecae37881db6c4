#include "E57Xml.hpp"

#include <memory>
#include <mutex>
#include <xercesc/framework/MemBufInputSource.hpp>
#include <xercesc/sax/SAXParseException.hpp>
#include <xercesc/sax2/Attributes.hpp>
#include <xercesc/sax2/DefaultHandler.hpp>
#include <xercesc/sax2/SAX2XMLReader.hpp>
#include <xercesc/sax2/XMLReaderFactory.hpp>
#include <xercesc/util/PlatformUtils.hpp>
#include <xercesc/util/TransService.hpp>
#include <xercesc/util/XMLString.hpp>

#include "travex/core/Error.hpp"

namespace travex::perception::e57 {

namespace xc = XERCES_CPP_NAMESPACE;

const XmlNode* XmlNode::child(std::string_view child_name) const {
  for (const auto& c : children)
    if (c.name == child_name) return &c;
  return nullptr;
}

std::optional<std::string> XmlNode::attribute(std::string_view key) const {
  const auto it = attributes.find(std::string(key));
  if (it == attributes.end()) return std::nullopt;
  return it->second;
}

namespace {

std::string utf8(const XMLCh* s) {
  if (s == nullptr) return {};
  xc::TranscodeToStr t(s, "UTF-8");
  return std::string(reinterpret_cast<const char*>(t.str()), t.length());
}

/// Builds the XmlNode tree from SAX events; errors become exceptions (SAXParseException).
class TreeBuilder : public xc::DefaultHandler {
 public:
  void startElement(const XMLCh* const, const XMLCh* const, const XMLCh* const qname,
                    const xc::Attributes& attrs) override {
    XmlNode node;
    node.name = utf8(qname);
    for (XMLSize_t i = 0; i < attrs.getLength(); ++i) {
      std::string key = utf8(attrs.getQName(i));
      std::string value = utf8(attrs.getValue(i));
      if (key == "type")
        node.type = value;
      else
        node.attributes.emplace(std::move(key), std::move(value));
    }
    stack_.push_back(std::move(node));
  }
  void endElement(const XMLCh* const, const XMLCh* const, const XMLCh* const) override {
    XmlNode node = std::move(stack_.back());
    stack_.pop_back();
    if (stack_.empty())
      root_ = std::move(node);
    else
      stack_.back().children.push_back(std::move(node));
  }
  void characters(const XMLCh* const chars, const XMLSize_t length) override {
    if (stack_.empty()) return;
    std::basic_string<XMLCh> s(chars, length);
    stack_.back().text += utf8(s.c_str());
  }
  void error(const xc::SAXParseException& e) override { throw e; }
  void fatalError(const xc::SAXParseException& e) override { throw e; }

  XmlNode root_;

 private:
  std::vector<XmlNode> stack_;
};

void initialiseXerces() {
  static std::once_flag once;
  std::call_once(once, [] { xc::XMLPlatformUtils::Initialize(); });
}

}  // namespace

XmlNode parseXml(const char* data, std::size_t size, const std::string& file) {
  initialiseXerces();
  std::unique_ptr<xc::SAX2XMLReader> parser(xc::XMLReaderFactory::createXMLReader());
  // E57 prefixes extension names ("nor:", "las:"); the tree keeps qualified names, so the
  // namespace feature stays off and undeclared prefixes cannot fail the parse.
  parser->setFeature(xc::XMLUni::fgSAX2CoreNameSpaces, false);
  parser->setFeature(xc::XMLUni::fgSAX2CoreValidation, false);
  parser->setFeature(xc::XMLUni::fgXercesLoadExternalDTD, false);
  TreeBuilder builder;
  parser->setContentHandler(&builder);
  parser->setErrorHandler(&builder);
  xc::MemBufInputSource source(reinterpret_cast<const XMLByte*>(data), size, "e57-xml");
  try {
    parser->parse(source);
  } catch (const xc::SAXParseException& e) {
    throw InvalidInput(file + ": E57 XML section is malformed at line " +
                       std::to_string(e.getLineNumber()) + ": " + utf8(e.getMessage()));
  } catch (const xc::XMLException& e) {
    throw InvalidInput(file + ": E57 XML section cannot be parsed: " + utf8(e.getMessage()));
  }
  if (builder.root_.name.empty())
    throw InvalidInput(file + ": E57 XML section has no root element");
  return std::move(builder.root_);
}

}  // namespace travex::perception::e57
