#pragma once
// Checks of written figures shared by the tests: a PNG decoded to pixels, an SVG parsed as XML (a
// small well-formedness parser: tags nest and close, attributes are quoted, entities are known), a PDF's
// header and trailer, and the PDF rendered to pixels by poppler's pdftoppm (tools/install-deps.sh installs
// poppler-utils).
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#include <stb_image.h>
#pragma GCC diagnostic pop

#include <fstream>
#include <sstream>

namespace kinhaptics::test {

/// The file's bytes ("" when it cannot be read).
inline std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Pixels {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  struct Px {
    int r, g, b;
  };
  Px At(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

/// The PNG at path as RGB; width 0 when it is not a PNG.
inline Pixels LoadPng(const std::string& path) {
  Pixels p;
  const std::string bytes = ReadBytes(path);
  if (bytes.size() < 8 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return p;
  int channels = 0;
  unsigned char* data = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(bytes.data()),
                                              static_cast<int>(bytes.size()), &p.width, &p.height, &channels, 3);
  if (data == nullptr) {
    p.width = p.height = 0;
    return p;
  }
  p.rgb.assign(data, data + static_cast<std::size_t>(p.width) * p.height * 3);
  stbi_image_free(data);
  return p;
}

/// Whether text is well-formed XML with one root element; why: the first problem found.
inline bool IsWellFormedXml(const std::string& text, std::string* why) {
  std::vector<std::string> open;
  int roots = 0;
  std::size_t i = 0;
  auto fail = [&](const std::string& w) {
    *why = w + " at byte " + std::to_string(i);
    return false;
  };
  auto is_name = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == ':' || c == '_' || c == '-' || c == '.';
  };
  while (i < text.size()) {
    if (text[i] != '<') {
      if (text[i] == '&') {
        const std::size_t semi = text.find(';', i);
        if (semi == std::string::npos || semi - i > 10) return fail("bad entity");
        const std::string ent = text.substr(i + 1, semi - i - 1);
        if (ent != "lt" && ent != "gt" && ent != "amp" && ent != "quot" && ent != "apos" && ent[0] != '#') {
          return fail("unknown entity &" + ent + ";");
        }
      } else if (open.empty() && !std::isspace(static_cast<unsigned char>(text[i]))) {
        return fail("text outside the root element");
      }
      ++i;
      continue;
    }
    if (text.compare(i, 4, "<!--") == 0) {
      const std::size_t e = text.find("-->", i);
      if (e == std::string::npos) return fail("unclosed comment");
      i = e + 3;
    } else if (text.compare(i, 9, "<![CDATA[") == 0) {
      const std::size_t e = text.find("]]>", i);
      if (e == std::string::npos) return fail("unclosed CDATA");
      i = e + 3;
    } else if (text.compare(i, 2, "<?") == 0) {
      const std::size_t e = text.find("?>", i);
      if (e == std::string::npos) return fail("unclosed processing instruction");
      i = e + 2;
    } else if (text.compare(i, 2, "<!") == 0) {
      const std::size_t e = text.find('>', i);
      if (e == std::string::npos) return fail("unclosed declaration");
      i = e + 1;
    } else if (text.compare(i, 2, "</") == 0) {
      std::size_t j = i + 2;
      while (j < text.size() && is_name(text[j])) ++j;
      const std::string name = text.substr(i + 2, j - i - 2);
      while (j < text.size() && std::isspace(static_cast<unsigned char>(text[j]))) ++j;
      if (j >= text.size() || text[j] != '>') return fail("bad end tag");
      if (open.empty() || open.back() != name) return fail("end tag </" + name + "> does not match");
      open.pop_back();
      i = j + 1;
    } else {
      std::size_t j = i + 1;
      while (j < text.size() && is_name(text[j])) ++j;
      const std::string name = text.substr(i + 1, j - i - 1);
      if (name.empty()) return fail("bad start tag");
      bool empty = false;
      for (;;) {
        while (j < text.size() && std::isspace(static_cast<unsigned char>(text[j]))) ++j;
        if (j >= text.size()) return fail("unclosed start tag <" + name);
        if (text[j] == '>') break;
        if (text.compare(j, 2, "/>") == 0) {
          empty = true;
          ++j;
          break;
        }
        const std::size_t a = j;
        while (j < text.size() && is_name(text[j])) ++j;
        if (j == a) return fail("bad attribute in <" + name);
        while (j < text.size() && std::isspace(static_cast<unsigned char>(text[j]))) ++j;
        if (j >= text.size() || text[j] != '=') return fail("attribute without a value in <" + name);
        ++j;
        while (j < text.size() && std::isspace(static_cast<unsigned char>(text[j]))) ++j;
        if (j >= text.size() || (text[j] != '"' && text[j] != '\'')) return fail("unquoted attribute in <" + name);
        const std::size_t e = text.find(text[j], j + 1);
        if (e == std::string::npos) return fail("unclosed attribute in <" + name);
        j = e + 1;
      }
      if (open.empty()) ++roots;
      if (!empty) open.push_back(name);
      i = j + 1;
    }
  }
  if (!open.empty()) return fail("unclosed <" + open.back() + ">");
  if (roots != 1) return fail(std::to_string(roots) + " root elements");
  return true;
}

/// Whether the file starts with %PDF- and ends with %%EOF (and a newline or not).
inline bool LooksLikePdf(const std::string& bytes) {
  if (bytes.compare(0, 5, "%PDF-") != 0) return false;
  const std::size_t eof = bytes.rfind("%%EOF");
  return eof != std::string::npos && bytes.size() - eof <= 7;
}

/// The first page of a PDF rendered by pdftoppm at `dpi`; width 0 when pdftoppm fails or is missing.
inline Pixels RenderPdf(const std::string& pdf, int dpi) {
  const std::string stem = pdf + ".page";
  const std::string cmd = "pdftoppm -png -singlefile -r " + std::to_string(dpi) + " '" + pdf + "' '" + stem + "' 2>&1";
  const int status = std::system(cmd.c_str());
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return {};
  Pixels p = LoadPng(stem + ".png");
  std::filesystem::remove(stem + ".png");
  return p;
}

/// Number of distinct grey levels (r = g = b) in p: text drawn anti-aliased leaves many levels between ink
/// and paper, a bitmap font two.
inline int CountGreyLevels(const Pixels& p) {
  std::vector<bool> seen(256, false);
  int n = 0;
  for (std::size_t i = 0; i + 2 < p.rgb.size(); i += 3) {
    if (p.rgb[i] == p.rgb[i + 1] && p.rgb[i] == p.rgb[i + 2] && !seen[p.rgb[i]]) {
      seen[p.rgb[i]] = true;
      ++n;
    }
  }
  return n;
}

}  // namespace kinhaptics::test
