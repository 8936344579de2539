#pragma once
// A safe reader of Python pickles (protocols 0 to 5, in-band data only), enough for the MANO
// model files: Python 2 pickles (protocol 2) of a dict holding numpy arrays, a scipy.sparse
// csc_matrix and chumpy Ch objects. Nothing is ever executed: a GLOBAL only names a class, and
// calling it (REDUCE, NEWOBJ, BUILD) makes an opaque Object that keeps the arguments and state.
// Only numpy arrays and dtypes (and the `_codecs.encode` Python 3 uses for bytes at protocol 2)
// are understood and turned into values.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/npy.h"

namespace hocap::io {

struct PickleValue {
  enum class Kind {
    None, Bool, Int, Float,
    Bytes,   // `bytes` (raw); also Python 2 `str`, see `latin1`
    String,  // `str` (Python 3) / `unicode` (Python 2), kept as UTF-8
    Tuple, List, Set, Dict,
    Global,  // a class or function named by GLOBAL/STACK_GLOBAL, never looked up
    Object,  // what calling a Global made: class name, arguments, BUILD state
    Array,   // a numpy ndarray (or numpy scalar), converted to C order
  };
  Kind kind = Kind::None;
  bool boolean = false;
  std::int64_t integer = 0;   // Int; larger integers are rejected
  double real = 0;            // Float
  std::string bytes;          // Bytes: raw bytes; String: UTF-8
  bool latin1 = false;        // Bytes from a Python 2 str: text is its latin1 decoding
  std::vector<const PickleValue*> items;  // Tuple, List, Set
  std::vector<std::pair<const PickleValue*, const PickleValue*>> entries;  // Dict, in order
  std::string module, name;   // Global and Object: the class (or callable) name
  const PickleValue* args = nullptr;   // Object: the argument tuple it was made with
  const PickleValue* state = nullptr;  // Object: the BUILD state, if any
  std::shared_ptr<const NpyArray> array;  // Array

  bool isText() const { return kind == Kind::String || (kind == Kind::Bytes && latin1); }
  // String, or a Python 2 str decoded as latin1 (as manopth loads with encoding='latin1'); UTF-8.
  std::string text() const;
  // Dict entry whose key is the text `key`; nullptr if none (or not a Dict).
  const PickleValue* find(std::string_view key) const;
  std::string qualifiedName() const { return module + "." + name; }
  // "a dict", "a numpy array float64 (778, 3)", "an object scipy.sparse._csc.csc_matrix": for errors.
  std::string describe() const;
};

// A parsed pickle; it owns every value, so values may refer to each other freely (the memo can
// share one value in many places, or even make cycles) without ownership questions.
class Pickle {
 public:
  const PickleValue& root() const { return *root_; }
  const std::filesystem::path& source() const { return source_; }

 private:
  friend class PickleParser;
  std::filesystem::path source_;
  std::vector<std::unique_ptr<PickleValue>> values_;
  const PickleValue* root_ = nullptr;
};

// Throws FormatError naming `source` on a malformed, truncated or unsupported pickle.
Pickle parsePickle(std::span<const std::byte> bytes, const std::filesystem::path& source);
Pickle readPickle(const std::filesystem::path& path);

// Helpers for the objects a model file holds; each throws FormatError naming `source` and `what`
// (the key or field being read) when the value is not what is asked for.

// A numpy array; a chumpy Ch (any class from a `chumpy` module) gives the array it wraps (its
// state's 'x', or 'a' for chumpy's wrapper ops).
const NpyArray& pickleArray(const PickleValue& value, const std::filesystem::path& source, const std::string& what);
// A dense row-major (C order) float64 matrix from a scipy.sparse csc_matrix or csr_matrix
// (state data, indices, indptr, _shape or shape); a numpy array or Ch of 2 dims is accepted too.
// `expectedShape`, when given, is checked before the dense matrix is allocated; without it a
// sparse matrix of more than 2^24 cells is refused.
NpyArray pickleDenseMatrix(const PickleValue& value, const std::filesystem::path& source, const std::string& what,
                           const std::vector<std::size_t>& expectedShape = {});

}  // namespace hocap::io
