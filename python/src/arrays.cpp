#include "arrays.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <unistd.h>

namespace catf::python {

namespace {

py::array as_array(const py::handle& value, const char* name) {
  py::array a = py::array::ensure(value);
  if (!a) {
    PyErr_Clear();
    throw py::type_error(std::string(name) + " must be a numpy array (or convertible to one)");
  }
  return a;
}

// The index of flat element `i` of a C-contiguous array, as "[2, 0]".
std::string index_text(const py::array& a, std::size_t i) {
  std::string out;
  for (py::ssize_t d = a.ndim() - 1; d >= 0; --d) {
    const std::size_t n = static_cast<std::size_t>(a.shape(d));
    out = std::to_string(i % n) + (out.empty() ? "" : ", ") + out;
    i /= n;
  }
  return "[" + out + "]";
}

// A C-contiguous copy of `a` with items of `itemsize` bytes must fit in this machine's memory:
// a zero-stride view of 2^40 rows is a few bytes to Python and terabytes once copied. Raises
// MemoryError naming the argument before anything is allocated.
void require_copy_fits(const py::array& a, std::size_t itemsize, const char* name) {
  double bytes = static_cast<double>(itemsize);
  for (py::ssize_t d = 0; d < a.ndim(); ++d) bytes *= static_cast<double>(a.shape(d));
  const double memory = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  if (bytes <= memory) return;
  PyErr_SetString(PyExc_MemoryError, (std::string(name) + ": an array of shape " + shape_text(a) + " needs " +
                                      std::to_string(static_cast<long long>(bytes / 1073741824.0)) + " GiB as " +
                                      std::to_string(itemsize) + "-byte numbers, more than this machine's memory")
                                         .c_str());
  throw py::error_already_set();
}

// The conversion `ensure` made, or the error it cleared raised again with the argument's name.
template <class A>
A converted(A a, const char* name) {
  if (a) return a;
  if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, (std::string(name) + ": cannot be converted to a C-contiguous numeric array").c_str());
  throw py::error_already_set();
}

bool is_c_contiguous_of(const py::array& a, char kind, std::size_t itemsize) {
  return a.dtype().kind() == kind && static_cast<std::size_t>(a.itemsize()) == itemsize &&
         (a.flags() & py::array::c_style) != 0;
}

}  // namespace

Doubles as_doubles(const py::handle& value, const char* name) {
  const py::array a = as_array(value, name);
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error(std::string(name) + " must hold real numbers, got dtype " +
                         py::str(a.dtype()).cast<std::string>());
  if (!is_c_contiguous_of(a, 'f', sizeof(double))) require_copy_fits(a, sizeof(double), name);
  Doubles d = converted(Doubles::ensure(a), name);
  // A misaligned buffer (rare: a view into raw bytes) is copied, so the C++ side reads doubles.
  if (reinterpret_cast<std::uintptr_t>(d.data()) % alignof(double) != 0) d = Doubles::ensure(d.attr("copy")());
  return d;
}

Flags as_flags(const py::handle& value, const char* name) {
  py::array a = as_array(value, name);
  const char kind = a.dtype().kind();
  if (kind != 'b' && kind != 'i' && kind != 'u')
    throw py::type_error(std::string(name) + " must be bool or integer 0/1, got dtype " +
                         py::str(a.dtype()).cast<std::string>());
  if (!is_c_contiguous_of(a, kind, 1)) require_copy_fits(a, 8, name);  // at most int64 copies
  if (kind == 'b') {
    // Read in place when every byte is 0 or 1, as numpy writes them; a bool array from raw bytes
    // can hold others (numpy reads any non-zero byte as True), so those are normalised in a copy.
    Flags bytes = Flags::ensure(a.attr("view")(py::dtype::of<std::uint8_t>()));
    if (!bytes) throw py::error_already_set();
    const std::uint8_t* b = bytes.data();
    if (std::all_of(b, b + bytes.size(), [](std::uint8_t v) { return v <= 1; })) return bytes;
    Flags copy = Flags::ensure(bytes.attr("copy")());
    if (!copy) throw py::error_already_set();
    std::uint8_t* w = copy.mutable_data();
    for (py::ssize_t i = 0; i < copy.size(); ++i) w[i] = w[i] != 0;
    return copy;
  } else {
    const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast> wide(a);
    for (py::ssize_t i = 0; i < wide.size(); ++i)
      if (wide.data()[i] != 0 && wide.data()[i] != 1)
        throw py::value_error(std::string(name) + index_text(wide, static_cast<std::size_t>(i)) + " is " +
                              std::to_string(wide.data()[i]) + ", expected 0 or 1");
  }
  Flags out = Flags::ensure(a);
  if (!out) throw py::error_already_set();
  return out;
}

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

void check_shape(const py::array& a, const char* name, const std::vector<py::ssize_t>& pattern, const char* text) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(pattern.size());
  for (std::size_t d = 0; ok && d < pattern.size(); ++d) ok = pattern[d] < 0 || a.shape(d) == pattern[d];
  if (!ok) throw py::value_error(std::string(name) + " must have shape " + text + ", got " + shape_text(a));
}

std::size_t first_non_finite(const double* values, std::size_t n) {
  // A double is nan or inf when its exponent bits are all ones: adding one to them carries into
  // the sign bit. Integer and/add/or on blocks vectorise, so finite input costs little.
  constexpr std::uint64_t kExponent = 0x7ff0000000000000ull, kOne = 0x0010000000000000ull;
  constexpr std::size_t kBlock = 512;
  for (std::size_t start = 0; start < n; start += kBlock) {
    const std::size_t end = std::min(n, start + kBlock);
    std::uint64_t carry = 0;
    for (std::size_t i = start; i < end; ++i) {
      std::uint64_t bits;
      std::memcpy(&bits, values + i, sizeof bits);
      carry |= (bits & kExponent) + kOne;
    }
    if (!(carry >> 63)) continue;
    for (std::size_t i = start; i < end; ++i)
      if (!std::isfinite(values[i])) return i;
  }
  return n;
}

void require_finite(const Doubles& a, const char* name) {
  const std::size_t n = static_cast<std::size_t>(a.size());
  std::size_t bad;
  {
    py::gil_scoped_release release;
    bad = first_non_finite(a.data(), n);
  }
  if (bad == n) return;
  const double v = a.data()[bad];
  throw py::value_error(std::string(name) + index_text(a, bad) + " is " +
                        (std::isnan(v) ? "nan"
                         : v > 0       ? "inf"
                                       : "-inf") +
                        ": catf needs finite values");
}

py::array_t<bool> bool_array(const std::vector<py::ssize_t>& shape) { return py::array_t<bool>(shape); }

void make_read_only(const py::array& a) {
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
}

py::array read_only_view(const double* data, const std::vector<py::ssize_t>& shape, const py::handle& owner) {
  py::array a(py::dtype::of<double>(), shape, {}, data, owner);
  make_read_only(a);
  return a;
}

}  // namespace catf::python
