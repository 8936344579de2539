#pragma once
// Writes Python pickles at protocol 2 in the shape a Python 2 program leaves them (str as
// BINSTRING), so that a file Studio writes in MANO's layout loads with
// `pickle.load(f, encoding='latin1')` exactly like a real MANO_RIGHT.pkl. A small stack
// language: push values, then combine them (tuple, dict, reduce, build) as the pickle VM does.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "io/npy.h"

namespace hocap::io {

class PickleWriter {
 public:
  PickleWriter();  // PROTO 2

  void none();
  void boolean(bool v);
  void integer(std::int64_t v);
  void real(double v);
  void str(std::string_view bytes);  // a Python 2 str
  void global(std::string_view module, std::string_view name);
  void mark();
  void tupleFromMark();              // (items pushed since mark)
  void tuple(int n);                 // the last n items (0 to 3)
  void emptyDict();
  void setItemsFromMark();           // key, value pairs pushed since mark into the dict below
  void reduce();                     // callable args -> callable(*args)
  void build();                      // object state -> object.__setstate__(state)

  // numpy.core.multiarray._reconstruct(ndarray, (0,), 'b') then its state, as numpy pickles.
  void ndarray(const NpyArray& array);
  // scipy.sparse.csc_matrix through copy_reg._reconstructor, state {_shape, data, indices, indptr}.
  void cscMatrix(std::size_t rows, std::size_t cols, const NpyArray& data, const NpyArray& indices, const NpyArray& indptr);

  // STOP, and the bytes.
  std::vector<std::byte> finish();

 private:
  void op(unsigned char code);
  void raw(const void* p, std::size_t n);
  void dtype(const NpyArray& array);
  std::vector<std::byte> out_;
};

}  // namespace hocap::io
