// A settings record's fields, each declared once: its key, where it lives in the record, its bounds. From
// that one declaration come reading (typed, bounded, unknown keys rejected: ConfigNode's messages), the
// resolved dump recorded beside a result (session.yaml, a dataset's build_config), and the defaults, which
// are the record's own member initialisers (or the record a caller starts from). The idea of diffusers'
// register_to_config, in C++:
//
//   const FieldTable<DiscussionParams>& discussionFields() {
//     static const auto table = FieldTable<DiscussionParams>()
//         .number("turn_median_s", &DiscussionParams::turn_median_s, 0.5, 600.0)
//         .number("turn_sigma", &DiscussionParams::turn_sigma, 0.0, 2.0);
//     return table;
//   }
//   DiscussionParams d = discussionFields().read(node);     // defaults: DiscussionParams{}
//   YAML::Node resolved = discussionFields().dump(d);
//
// Fields are read in declaration order, so a bound may depend on a field declared before it
// (`&StyleParams::gesture_min_m` as the minimum of gesture_max_m). A field may also live in a nested member
// (an accessor lambda), and a whole nested record may be a section with a table of its own.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "diffusion_facilitator/core/config/config_node.h"

namespace diffusion_facilitator {

// A bound of a field of type T: a constant, another field of the record, or any function of the record as
// read so far.
template <typename Record, typename T>
class FieldBound {
 public:
  FieldBound(T value) : get_([value](const Record&) { return value; }) {}  // NOLINT: implicit by design
  // Another field (a template, so that a literal 0 is a number, not a null member pointer).
  template <typename M, std::enable_if_t<std::is_member_object_pointer_v<M>, int> = 0>
  FieldBound(M field) : get_([field](const Record& r) { return static_cast<T>(r.*field); }) {}  // NOLINT
  template <typename F, std::enable_if_t<!std::is_member_object_pointer_v<F> && !std::is_arithmetic_v<F> &&
                                             std::is_invocable_r_v<T, F, const Record&>,
                                         int> = 0>
  FieldBound(F f) : get_(std::move(f)) {}  // NOLINT
  T operator()(const Record& r) const { return get_(r); }

 private:
  std::function<T(const Record&)> get_;
};

template <typename Record>
class FieldTable {
 public:
  // Where a field of type T lives: a member pointer, or a function returning a reference into the record.
  template <typename T>
  using Access = std::function<T&(Record&)>;

  template <typename T>
  static Access<T> member(T Record::*field) {
    return [field](Record& r) -> T& { return r.*field; };
  }

  // A floating-point number within [min, max].
  template <typename Place>
  FieldTable& number(const std::string& key, Place place, FieldBound<Record, double> min,
                     FieldBound<Record, double> max) {
    Access<double> at = access<double>(place);
    return add(
        key, [=](const ConfigNode& n, Record& r) { at(r) = n.getDouble(key, at(r), min(r), max(r)); },
        [=](const Record& r, YAML::Node& out) { out[key] = at(const_cast<Record&>(r)); });
  }

  // An angle written in degrees (the key says so, "..._deg") and kept in radians.
  template <typename Place>
  FieldTable& angleDegrees(const std::string& key, Place place, double min_deg, double max_deg) {
    Access<double> at = access<double>(place);
    constexpr double kDeg = 3.14159265358979323846 / 180.0;
    return add(
        key, [=](const ConfigNode& n, Record& r) { at(r) = n.getDouble(key, at(r) / kDeg, min_deg, max_deg) * kDeg; },
        [=](const Record& r, YAML::Node& out) { out[key] = at(const_cast<Record&>(r)) / kDeg; });
  }

  // An integer of any integral type, within [min, max].
  template <typename Int, typename Place>
  FieldTable& integer(const std::string& key, Place place, FieldBound<Record, std::int64_t> min,
                      FieldBound<Record, std::int64_t> max) {
    static_assert(std::is_integral_v<Int>, "integer fields hold an integral type");
    Access<Int> at = access<Int>(place);
    return add(
        key,
        [=](const ConfigNode& n, Record& r) {
          at(r) = static_cast<Int>(n.getInt(key, static_cast<std::int64_t>(at(r)), min(r), max(r)));
        },
        [=](const Record& r, YAML::Node& out) { out[key] = at(const_cast<Record&>(r)); });
  }

  template <typename Place>
  FieldTable& flag(const std::string& key, Place place) {
    Access<bool> at = access<bool>(place);
    return add(
        key, [=](const ConfigNode& n, Record& r) { at(r) = n.getBool(key, at(r)); },
        [=](const Record& r, YAML::Node& out) { out[key] = at(const_cast<Record&>(r)); });
  }

  // Any string (allowed empty), or one of `allowed` when that is given.
  template <typename Place>
  FieldTable& text(const std::string& key, Place place, std::vector<std::string> allowed = {}) {
    Access<std::string> at = access<std::string>(place);
    return add(
        key,
        [=](const ConfigNode& n, Record& r) {
          at(r) = allowed.empty() ? n.getString(key, at(r)) : n.getChoice(key, allowed, at(r));
        },
        [=](const Record& r, YAML::Node& out) { out[key] = at(const_cast<Record&>(r)); });
  }

  // An enumeration, written by its names (ConfigNode::getEnum).
  template <typename E, typename Place>
  FieldTable& choice(const std::string& key, Place place, EnumNames<E> names) {
    Access<E> at = access<E>(place);
    return add(
        key, [=](const ConfigNode& n, Record& r) { at(r) = n.getEnum(key, names, at(r)); },
        [=](const Record& r, YAML::Node& out) { out[key] = enumName(names, at(const_cast<Record&>(r))); });
  }

  // A list of numbers.
  template <typename Place>
  FieldTable& numbers(const std::string& key, Place place) {
    Access<std::vector<double>> at = access<std::vector<double>>(place);
    return add(
        key, [=](const ConfigNode& n, Record& r) { at(r) = n.getDoubleList(key, at(r)); },
        [=](const Record& r, YAML::Node& out) {
          YAML::Node list(YAML::NodeType::Sequence);
          for (double v : at(const_cast<Record&>(r))) list.push_back(v);
          out[key] = list;
        });
  }

  // A nested mapping `key` read into a sub-record with its own table (its keys checked there).
  template <typename Sub, typename Place>
  FieldTable& section(const std::string& key, Place place, const FieldTable<Sub>& table) {
    Access<Sub> at = access<Sub>(place);
    return add(
        key, [=](const ConfigNode& n, Record& r) { table.readInto(n.child(key), at(r)); },
        [=](const Record& r, YAML::Node& out) { out[key] = table.dump(at(const_cast<Record&>(r))); });
  }

  // The fields of a sub-record at this level (no mapping of their own): `table`'s keys join this table's.
  template <typename Sub, typename Place>
  FieldTable& inlined(Place place, const FieldTable<Sub>& table) {
    Access<Sub> at = access<Sub>(place);
    for (const auto& f : table.fields_) {
      auto read = f.read;
      auto dump = f.dump;
      add(f.key,
          read
              ? std::function<void(const ConfigNode&, Record&)>([=](const ConfigNode& n, Record& r) { read(n, at(r)); })
              : nullptr,
          dump ? std::function<void(const Record&, YAML::Node&)>(
                     [=](const Record& r, YAML::Node& out) { dump(at(const_cast<Record&>(r)), out); })
               : nullptr);
    }
    return *this;
  }

  // A key whose reading and dump the caller does itself (a layout of several lists, a derived value):
  // `read` and `dump` may be empty (then the key is only known, not read or dumped here).
  FieldTable& custom(const std::string& key, std::function<void(const ConfigNode&, Record&)> read,
                     std::function<void(const Record&, YAML::Node&)> dump) {
    return add(key, std::move(read), std::move(dump));
  }
  // A key that is allowed here but read elsewhere (by another table or the caller).
  FieldTable& known(const std::string& key) { return add(key, nullptr, nullptr); }

  // The keys, in declaration order (the rejectUnknownKeys list).
  std::vector<std::string> keys() const {
    std::vector<std::string> out;
    for (const Field& f : fields_) out.push_back(f.key);
    return out;
  }

  // Reads `node` over `record` (whose values are the defaults): unknown keys first, so that a typo is reported
  // before any value is checked; then every field in order.
  void readInto(const ConfigNode& node, Record& record) const {
    node.rejectUnknownKeys(keys());
    readFieldsInto(node, record);
  }
  // Only this table's fields, for a section that holds other records' keys too (whose reader rejects the
  // unknown ones).
  void readFieldsInto(const ConfigNode& node, Record& record) const {
    for (const Field& f : fields_)
      if (f.read) f.read(node, record);
  }
  Record read(const ConfigNode& node, Record start = Record{}) const {
    readInto(node, start);
    return start;
  }

  // Every field as used, in declaration order.
  YAML::Node dump(const Record& record) const {
    YAML::Node out(YAML::NodeType::Map);
    for (const Field& f : fields_)
      if (f.dump) f.dump(record, out);
    return out;
  }

 private:
  struct Field {
    std::string key;
    std::function<void(const ConfigNode&, Record&)> read;
    std::function<void(const Record&, YAML::Node&)> dump;
  };

  template <typename T, typename Place>
  static Access<T> access(Place place) {
    if constexpr (std::is_member_object_pointer_v<Place>)
      return member<T>(place);
    else
      return Access<T>(std::move(place));
  }

  FieldTable& add(const std::string& key, std::function<void(const ConfigNode&, Record&)> read,
                  std::function<void(const Record&, YAML::Node&)> dump) {
    for (const Field& f : fields_)
      if (f.key == key) throw std::logic_error("settings field '" + key + "' declared twice");
    fields_.push_back({key, std::move(read), std::move(dump)});
    return *this;
  }

  std::vector<Field> fields_;

  template <typename Other>
  friend class FieldTable;
};

}  // namespace diffusion_facilitator
