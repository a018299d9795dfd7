// The key table: one row per configuration key, naming the key, how its value is read (type,
// range, required, the checks that follow it) and how it is written. read_section() and
// write_section() walk the same rows, so the file palpad reads and the effective configuration it
// logs and stores with every run (to_yaml) cannot disagree on a key. The rows are in keys.cpp.
#pragma once

#include <yaml-cpp/yaml.h>

#include <functional>
#include <string>
#include <vector>

#include "config/yaml_reader.hpp"

namespace palpa::daemon::config_schema {

// What every reader is given besides its section: the configuration read so far (later sections'
// checks refer to earlier ones: explorer forces against limits.max_grip_force) and the options.
struct ReadContext {
  const Config& root;
  ModelFile model_file;
};

enum class Need { kOptional, kRequired };
enum class Quote { kPlain, kDouble };  // how a string is written: "" for an empty one

template <class S>
struct Key {
  using Read = std::function<void(SectionReader&, S&, const ReadContext&)>;
  using Write = std::function<void(YAML::Emitter&, const S&)>;
  using Check = std::function<void(const SectionReader&, S&, const ReadContext&)>;
  using Written = std::function<bool(const S&)>;

  const char* name;
  Read read;        // takes the key `name` out of the section into S
  Write write;      // emits the value (the writer has emitted the key)
  Check after;      // cross-key checks and dependent defaults, right after the read
  Written written;  // empty: always written

  Key then(Check check) && {
    after = std::move(check);
    return std::move(*this);
  }
  Key written_if(Written w) && {
    written = std::move(w);
    return std::move(*this);
  }
};

template <class S>
using Keys = std::vector<Key<S>>;

template <class S>
void read_keys(SectionReader& s, S& c, const Keys<S>& keys, const ReadContext& ctx) {
  for (const auto& k : keys) {
    k.read(s, c, ctx);
    if (k.after) {
      k.after(s, c, ctx);
    }
  }
  s.finish();
}

template <class S>
void write_keys(YAML::Emitter& out, const S& c, const Keys<S>& keys) {
  out << YAML::BeginMap;
  for (const auto& k : keys) {
    if (!k.written || k.written(c)) {
      out << YAML::Key << k.name << YAML::Value;
      k.write(out, c);
    }
  }
  out << YAML::EndMap;
}

// Row makers, one per kind of value.

template <class S, class Int>
Key<S> integer(const char* name, Int S::*m, long long lo, long long hi,
               Need need = Need::kOptional) {
  return {name,
          [=](SectionReader& s, S& c, const ReadContext&) {
            s.integer(name, c.*m, lo, hi, need == Need::kRequired);
          },
          [=](YAML::Emitter& out, const S& c) { out << c.*m; },
          {},
          {}};
}

template <class S>
Key<S> number(const char* name, double S::*m, double lo, double hi, Need need = Need::kOptional) {
  return {name,
          [=](SectionReader& s, S& c, const ReadContext&) {
            s.number(name, c.*m, lo, hi, need == Need::kRequired);
          },
          [=](YAML::Emitter& out, const S& c) { out << format_number(c.*m); },
          {},
          {}};
}

template <class S>
Key<S> boolean(const char* name, bool S::*m) {
  return {name,
          [=](SectionReader& s, S& c, const ReadContext&) { s.boolean(name, c.*m); },
          [=](YAML::Emitter& out, const S& c) { out << c.*m; },
          {},
          {}};
}

template <class S>
Key<S> text(const char* name, std::string S::*m, Quote quote = Quote::kPlain) {
  return {name,
          [=](SectionReader& s, S& c, const ReadContext&) { s.string(name, c.*m); },
          [=](YAML::Emitter& out, const S& c) {
            if (quote == Quote::kDouble) {
              out << YAML::DoubleQuoted;
            }
            out << c.*m;
          },
          {},
          {}};
}

template <class S>
Key<S> path(const char* name, std::filesystem::path S::*m, Need need = Need::kOptional) {
  return {name,
          [=](SectionReader& s, S& c, const ReadContext&) {
            s.path_value(name, c.*m, need == Need::kRequired);
          },
          [=](YAML::Emitter& out, const S& c) { out << (c.*m).string(); },
          {},
          {}};
}

template <class S, class E, std::size_t N>
Key<S> enumeration(const char* name, E S::*m, const Names<E, N>& names, Need need = Need::kOptional,
                   Quote quote = Quote::kPlain) {
  return {name,
          [=, &names](SectionReader& s, S& c, const ReadContext&) {
            s.enumeration(name, c.*m, names, need == Need::kRequired);
          },
          [=, &names](YAML::Emitter& out, const S& c) {
            if (quote == Quote::kDouble) {
              out << YAML::DoubleQuoted;
            }
            out << std::string(name_of(c.*m, names));
          },
          {},
          {}};
}

// A map of its own (gripper.can) read into the member `m` through its own rows.
template <class S, class T>
Key<S> section(const char* name, T S::*m, const Keys<T>& keys, Need need = Need::kOptional) {
  return {name,
          [=, &keys](SectionReader& s, S& c, const ReadContext& ctx) {
            if (need == Need::kRequired && !s.has(name)) {
              fail_at(s.key_path(name), "required key missing");
            }
            SectionReader inner = s.section(name);
            read_keys(inner, c.*m, keys, ctx);
          },
          [=, &keys](YAML::Emitter& out, const S& c) { write_keys(out, c.*m, keys); },
          {},
          {}};
}

// A map whose keys are members of the enclosing struct (fingers[i].calibration).
template <class S>
Key<S> nested(const char* name, const Keys<S>& keys, Need need = Need::kOptional) {
  return {name,
          [=, &keys](SectionReader& s, S& c, const ReadContext& ctx) {
            if (need == Need::kRequired && !s.has(name)) {
              fail_at(s.key_path(name), "required key missing");
            }
            SectionReader inner = s.section(name);
            read_keys(inner, c, keys, ctx);
          },
          [&keys](YAML::Emitter& out, const S& c) { write_keys(out, c, keys); },
          {},
          {}};
}

// Anything else: its own reader and writer.
template <class S>
Key<S> custom(const char* name, typename Key<S>::Read read, typename Key<S>::Write write) {
  return {name, std::move(read), std::move(write), {}, {}};
}

}  // namespace palpa::daemon::config_schema
