#include "cascade/io/toml_document.h"

#include "cascade/io/toml_fields.h"

namespace cascade::io {

TomlDocument::TomlDocument() : contents_(std::make_shared<const Contents>()) {}

bool TomlDocument::Parse(const std::string& text, const std::string& name, TomlDocument* out, std::string* error) {
  auto contents = std::make_shared<Contents>();
  contents->name = name;
  try {
    contents->root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    *error = name + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description());
    return false;
  }
  out->contents_ = std::move(contents);
  return true;
}

const std::string& TomlDocument::name() const { return contents_->name; }

namespace {

template <class T>
void Put(toml::table* root, const std::string& key, T value) {
  toml::table* t = root;
  size_t start = 0;
  for (size_t dot; (dot = key.find('.', start)) != std::string::npos; start = dot + 1) {
    const std::string part = key.substr(start, dot - start);
    if (!t->get_as<toml::table>(part)) t->insert_or_assign(part, toml::table{});
    t = t->get_as<toml::table>(part);
  }
  t->insert_or_assign(key.substr(start), value);
}

}  // namespace

void TomlDocument::Set(const std::string& key, bool value) {
  auto copy = std::make_shared<Contents>(*contents_);
  Put(&copy->root, key, value);
  contents_ = std::move(copy);
}

void TomlDocument::Set(const std::string& key, double value) {
  auto copy = std::make_shared<Contents>(*contents_);
  Put(&copy->root, key, value);
  contents_ = std::move(copy);
}

}  // namespace cascade::io
