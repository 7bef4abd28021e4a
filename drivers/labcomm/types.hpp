#pragma once

// Value containers that map onto LabComm types without heap allocation: strings and variable-size arrays
// keep their elements inline up to a compile-time capacity, so a sample struct has a fixed size in memory
// even when its wire size varies.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace cellguard::labcomm {

// A LabComm string with inline storage for up to Capacity bytes (UTF-8, not NUL-terminated).
template <std::size_t Capacity>
class BoundedString {
 public:
  static constexpr std::size_t kCapacity = Capacity;

  constexpr BoundedString() = default;

  // Returns false, and leaves the string unchanged, when text does not fit.
  constexpr bool assign(std::string_view text) noexcept {
    if (text.size() > Capacity) return false;
    std::copy(text.begin(), text.end(), chars_.begin());
    size_ = text.size();
    return true;
  }

  constexpr void clear() noexcept { size_ = 0; }
  [[nodiscard]] constexpr std::string_view view() const noexcept { return {chars_.data(), size_}; }
  [[nodiscard]] constexpr std::size_t size() const noexcept { return size_; }
  [[nodiscard]] constexpr bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return Capacity; }
  [[nodiscard]] constexpr char* data() noexcept { return chars_.data(); }

  // For decoders: the caller has checked size <= Capacity and filled data().
  constexpr void set_size(std::size_t size) noexcept { size_ = std::min(size, Capacity); }

  friend constexpr bool operator==(const BoundedString& a, const BoundedString& b) noexcept {
    return a.view() == b.view();
  }

 private:
  std::array<char, Capacity> chars_{};
  std::size_t size_ = 0;
};

// A LabComm array with only fixed dimensions, e.g. FixedArray<int, 2, 3> is `int m[2, 3]` (one array type
// with two dimensions, row-major). For one dimension std::array<T, N> gives the same signature; note that
// std::array<std::array<int, 3>, 2> is `int m[2][3]`, an array of arrays, which has another signature.
template <class T, std::uint32_t... Dims>
struct FixedArray {
  static_assert(sizeof...(Dims) >= 1, "an array needs at least one dimension");
  static_assert(((Dims > 0) && ...), "fixed dimensions must be positive; use BoundedArray for variable ones");

  static constexpr std::size_t kRank = sizeof...(Dims);
  static constexpr std::array<std::uint32_t, kRank> kDims{Dims...};
  static constexpr std::size_t kSize = (std::size_t{Dims} * ...);

  std::array<T, kSize> elements{};

  // Row-major element access: at(i, j) of FixedArray<T, R, C> is elements[i * C + j].
  template <class... Index>
  constexpr T& at(Index... index) noexcept {
    return elements[flat_index(index...)];
  }
  template <class... Index>
  constexpr const T& at(Index... index) const noexcept {
    return elements[flat_index(index...)];
  }

  friend constexpr bool operator==(const FixedArray&, const FixedArray&) = default;

 private:
  template <class... Index>
  static constexpr std::size_t flat_index(Index... index) noexcept {
    static_assert(sizeof...(Index) == kRank, "one index per dimension");
    const std::array<std::size_t, kRank> idx{static_cast<std::size_t>(index)...};
    std::size_t flat = 0;
    for (std::size_t d = 0; d < kRank; ++d) flat = flat * kDims[d] + idx[d];
    return flat;
  }
};

// Marks a variable dimension in BoundedArray, as 0 (or `_` in LabComm's language) does in a signature.
inline constexpr std::uint32_t kVariable = 0;

// A LabComm array with at least one variable dimension and inline storage for up to Capacity elements.
// BoundedArray<double, 64, kVariable, 3> is `double m[_, 3]` holding at most 64 elements (21 rows).
template <class T, std::size_t Capacity, std::uint32_t... Dims>
class BoundedArray {
 public:
  static_assert(sizeof...(Dims) >= 1, "an array needs at least one dimension");
  static_assert(((Dims == kVariable) || ...), "use FixedArray or std::array when no dimension is variable");

  static constexpr std::size_t kRank = sizeof...(Dims);
  static constexpr std::array<std::uint32_t, kRank> kDims{Dims...};
  static constexpr std::size_t kCapacity = Capacity;

  constexpr BoundedArray() noexcept {
    for (std::size_t d = 0; d < kRank; ++d) extents_[d] = kDims[d];
  }

  // Sets every extent (fixed dimensions must keep their declared value). Returns false, and changes
  // nothing, if a fixed dimension differs or the element count exceeds Capacity.
  constexpr bool resize(const std::array<std::uint32_t, kRank>& extents) noexcept {
    std::size_t count = 1;
    for (std::size_t d = 0; d < kRank; ++d) {
      if (kDims[d] != kVariable && extents[d] != kDims[d]) return false;
      if (extents[d] != 0 && count > Capacity / extents[d]) return false;
      count *= extents[d];
    }
    if (count > Capacity) return false;
    extents_ = extents;
    return true;
  }

  // One-dimensional convenience.
  constexpr bool resize(std::size_t count) noexcept requires(kRank == 1) {
    if (count > Capacity) return false;
    extents_[0] = static_cast<std::uint32_t>(count);
    return true;
  }
  constexpr bool push_back(const T& value) noexcept requires(kRank == 1) {
    if (extents_[0] >= Capacity) return false;
    elements_[extents_[0]++] = value;
    return true;
  }

  [[nodiscard]] constexpr std::size_t size() const noexcept {
    std::size_t count = 1;
    for (const auto e : extents_) count *= e;
    return count;
  }
  [[nodiscard]] constexpr bool empty() const noexcept { return size() == 0; }
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return Capacity; }
  [[nodiscard]] constexpr std::uint32_t extent(std::size_t dim) const noexcept { return extents_[dim]; }
  [[nodiscard]] constexpr const std::array<std::uint32_t, kRank>& extents() const noexcept {
    return extents_;
  }

  constexpr T& operator[](std::size_t flat) noexcept { return elements_[flat]; }
  constexpr const T& operator[](std::size_t flat) const noexcept { return elements_[flat]; }
  constexpr T* begin() noexcept { return elements_.data(); }
  constexpr T* end() noexcept { return elements_.data() + size(); }
  constexpr const T* begin() const noexcept { return elements_.data(); }
  constexpr const T* end() const noexcept { return elements_.data() + size(); }

  // Equal extents and equal elements in use; unused storage does not matter.
  friend constexpr bool operator==(const BoundedArray& a, const BoundedArray& b) noexcept {
    return a.extents_ == b.extents_ && std::equal(a.begin(), a.end(), b.begin());
  }

 private:
  std::array<T, Capacity> elements_{};
  std::array<std::uint32_t, kRank> extents_{};
};

template <class T, std::size_t Capacity>
using BoundedVector = BoundedArray<T, Capacity, kVariable>;

// LabComm's sample_ref: the sender's id of a sample (0 = null), sent as 4 bytes. Translating it to a local
// sample is the application's business (it would need the peer's SAMPLE_REF packets).
struct SampleRef {
  std::uint32_t id = 0;
  friend constexpr bool operator==(const SampleRef&, const SampleRef&) = default;
};

}  // namespace cellguard::labcomm
