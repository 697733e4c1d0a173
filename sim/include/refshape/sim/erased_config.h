// A config struct behind a type-erased holder (ErasedConfig), for the kinds of a registry whose
// parameter structs the scenario cannot name (sim/strategy_registry.h): the holder keeps one
// struct with a `Serialize(Archive*)` (the config pattern, refshape/io/config_archive.h) and is
// itself visited like any nested config, by every archive: the YAML reader and writer, the
// validate archive, and the listers of keys, units and ranges, with the same keys, ranges and
// messages as if the struct were a plain member.
//
// How: ErasedConfig::Serialize(A*) wraps the archive in AnyArchiveOf<A>, an implementation of the
// abstract AnyArchive, and hands that to the struct's Serialize. AnyArchive offers what an archive
// offers (config_archive.h "What an archive offers"); an enum is passed as its index with its
// names, a nested config as a function that serializes it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "refshape/io/range.h"

namespace refshape::sim {

// An enum value seen through AnyArchive: its underlying integer.
enum class ErasedChoice : long {};

class AnyArchive {
 public:
  virtual ~AnyArchive() = default;

  virtual void Visit(const char* key, double* v, const io::Range& r) = 0;
  virtual void Visit(const char* key, int* v, const io::Range& r) = 0;
  virtual void Visit(const char* key, std::uint64_t* v, const io::Range& r) = 0;
  virtual void Visit(const char* key, Eigen::Vector3d* v, const io::Range& r) = 0;
  virtual void VisitPerAxis(const char* key, Eigen::Vector3d* v, const io::Range& r) = 0;
  virtual void VisitChoice(const char* key, ErasedChoice* v, io::ChoiceNames<ErasedChoice> names) = 0;
  virtual void VisitNested(const char* key, const std::function<void(AnyArchive*)>& serialize) = 0;
  virtual void VisitEither(const char* key1, std::optional<double>* v1, const io::Range& r1, const char* key2,
                           std::optional<double>* v2, const io::Range& r2) = 0;
  virtual void VisitPath(const char* key, std::filesystem::path* v, std::string_view allowed) = 0;
  virtual void Require(bool condition, const char* key, double value, std::string_view problem,
                       const std::string& allowed) = 0;
  virtual void Require(bool condition, const char* key, const Eigen::Vector3d& value, std::string_view problem,
                       const std::string& allowed) = 0;

  // What a config's Serialize calls for an enum and for a nested config.
  template <class E>
    requires std::is_enum_v<E>
  void Visit(const char* key, E* v, io::ChoiceNames<std::type_identity_t<E>> names) {
    std::vector<std::pair<ErasedChoice, std::string_view>> erased;
    erased.reserve(names.size());
    for (const auto& [value, name] : names) erased.emplace_back(static_cast<ErasedChoice>(value), name);
    ErasedChoice e = static_cast<ErasedChoice>(*v);
    VisitChoice(key, &e, erased);
    *v = static_cast<E>(e);
  }
  template <class T>
    requires requires(T& t, AnyArchive* a) { t.Serialize(a); }
  void Visit(const char* key, T* config) {
    VisitNested(key, [config](AnyArchive* a) { config->Serialize(a); });
  }
};

// AnyArchive over a concrete archive (not owned).
template <class A>
class AnyArchiveOf final : public AnyArchive {
 public:
  explicit AnyArchiveOf(A* archive) : a_(archive) {}

  using AnyArchive::Visit;
  void Visit(const char* key, double* v, const io::Range& r) override { a_->Visit(key, v, r); }
  void Visit(const char* key, int* v, const io::Range& r) override { a_->Visit(key, v, r); }
  void Visit(const char* key, std::uint64_t* v, const io::Range& r) override { a_->Visit(key, v, r); }
  void Visit(const char* key, Eigen::Vector3d* v, const io::Range& r) override { a_->Visit(key, v, r); }
  void VisitPerAxis(const char* key, Eigen::Vector3d* v, const io::Range& r) override { a_->VisitPerAxis(key, v, r); }
  void VisitChoice(const char* key, ErasedChoice* v, io::ChoiceNames<ErasedChoice> names) override {
    a_->Visit(key, v, names);
  }
  void VisitNested(const char* key, const std::function<void(AnyArchive*)>& serialize) override {
    Nested nested{serialize};
    a_->Visit(key, &nested);
  }
  void VisitEither(const char* key1, std::optional<double>* v1, const io::Range& r1, const char* key2,
                   std::optional<double>* v2, const io::Range& r2) override {
    a_->VisitEither(key1, v1, r1, key2, v2, r2);
  }
  void VisitPath(const char* key, std::filesystem::path* v, std::string_view allowed) override {
    a_->VisitPath(key, v, allowed);
  }
  void Require(bool condition, const char* key, double value, std::string_view problem,
               const std::string& allowed) override {
    a_->Require(condition, key, value, problem, allowed);
  }
  void Require(bool condition, const char* key, const Eigen::Vector3d& value, std::string_view problem,
               const std::string& allowed) override {
    a_->Require(condition, key, value, problem, allowed);
  }

 private:
  // A nested config for the concrete archive: its child archive is wrapped in turn.
  struct Nested {
    const std::function<void(AnyArchive*)>& serialize;
    template <class B>
    void Serialize(B* b) {
      AnyArchiveOf<B> any(b);
      serialize(&any);
    }
  };

  A* a_;
};

// One config struct of any type with a Serialize(Archive*); copyable (a copy holds a copy).
class ErasedConfig {
 public:
  template <class P>
    requires(!std::is_same_v<std::decay_t<P>, ErasedConfig>)
  explicit ErasedConfig(P value) : impl_(std::make_unique<Model<std::decay_t<P>>>(std::move(value))) {}
  ErasedConfig(const ErasedConfig& other) : impl_(other.impl_->Clone()) {}
  ErasedConfig& operator=(const ErasedConfig& other) {
    if (this != &other) impl_ = other.impl_->Clone();
    return *this;
  }
  ErasedConfig(ErasedConfig&&) noexcept = default;
  ErasedConfig& operator=(ErasedConfig&&) noexcept = default;

  // Visited like the struct it holds.
  template <class A>
  void Serialize(A* a) {
    AnyArchiveOf<A> any(a);
    impl_->Serialize(&any);
  }

  // The struct, if it is a P; else null.
  template <class P>
  const P* get() const noexcept {
    const auto* m = dynamic_cast<const Model<P>*>(impl_.get());
    return m ? &m->value : nullptr;
  }
  template <class P>
  P* get() noexcept {
    auto* m = dynamic_cast<Model<P>*>(impl_.get());
    return m ? &m->value : nullptr;
  }

 private:
  struct Concept {
    virtual ~Concept() = default;
    virtual std::unique_ptr<Concept> Clone() const = 0;
    virtual void Serialize(AnyArchive* a) = 0;
  };
  template <class P>
  struct Model final : Concept {
    explicit Model(P v) : value(std::move(v)) {}
    std::unique_ptr<Concept> Clone() const override { return std::make_unique<Model>(value); }
    void Serialize(AnyArchive* a) override { value.Serialize(a); }
    P value;
  };

  std::unique_ptr<Concept> impl_;
};

}  // namespace refshape::sim
