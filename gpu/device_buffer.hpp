#pragma once
/// @file device_buffer.hpp
/// Owning buffers of device memory and of page-locked host memory. They grow (reallocate) only when asked
/// for more than they hold, so a time step whose sizes do not grow allocates nothing.

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

#include "gpu/cuda_check.hpp"

namespace softinv::gpu {

/// Device memory for `size()` elements of T (cudaMalloc), released on destruction.
template <typename T>
class DeviceBuffer {
 public:
  DeviceBuffer() = default;
  explicit DeviceBuffer(std::size_t count) { reserve(count); }
  ~DeviceBuffer() { release(); }
  DeviceBuffer(const DeviceBuffer&) = delete;
  DeviceBuffer& operator=(const DeviceBuffer&) = delete;
  DeviceBuffer(DeviceBuffer&& other) noexcept { swap(other); }
  DeviceBuffer& operator=(DeviceBuffer&& other) noexcept {
    swap(other);
    return *this;
  }

  /// Makes room for at least `count` elements; the old contents are lost when it reallocates.
  void reserve(std::size_t count) {
    if (count <= capacity_) return;
    release();
    SOFTINV_GPU_CHECK(cudaMalloc(reinterpret_cast<void**>(&data_), count * sizeof(T)));
    capacity_ = count;
  }
  [[nodiscard]] T* data() const { return data_; }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }

  /// Asynchronous copy of `count` elements from host memory `src` on `stream`.
  void upload(const T* src, std::size_t count, cudaStream_t stream) {
    reserve(count);
    SOFTINV_GPU_CHECK(cudaMemcpyAsync(data_, src, count * sizeof(T), cudaMemcpyHostToDevice, stream));
  }

  /// Asynchronous copy of `src` on `stream`. An empty `src` still leaves a valid (one-element) allocation,
  /// so that kernels can be given the pointer. `src` must outlive the copy.
  void upload(const std::vector<T>& src, cudaStream_t stream) {
    reserve(std::max<std::size_t>(src.size(), 1));
    if (!src.empty()) upload(src.data(), src.size(), stream);
  }

 private:
  void release() noexcept {
    if (data_ != nullptr) cudaFree(data_);  // cudaFree's status is not checked: a destructor must not throw
    data_ = nullptr;
    capacity_ = 0;
  }
  void swap(DeviceBuffer& other) noexcept {
    std::swap(data_, other.data_);
    std::swap(capacity_, other.capacity_);
  }
  T* data_ = nullptr;
  std::size_t capacity_ = 0;
};

/// Page-locked host memory (cudaMallocHost), so that copies to and from the device run at full speed.
template <typename T>
class PinnedBuffer {
 public:
  PinnedBuffer() = default;
  ~PinnedBuffer() {
    if (data_ != nullptr) cudaFreeHost(data_);
  }
  PinnedBuffer(const PinnedBuffer&) = delete;
  PinnedBuffer& operator=(const PinnedBuffer&) = delete;

  void reserve(std::size_t count) {
    if (count <= capacity_) return;
    if (data_ != nullptr) cudaFreeHost(data_);
    data_ = nullptr;
    capacity_ = 0;
    SOFTINV_GPU_CHECK(cudaMallocHost(reinterpret_cast<void**>(&data_), count * sizeof(T)));
    capacity_ = count;
  }
  [[nodiscard]] T* data() const { return data_; }

 private:
  T* data_ = nullptr;
  std::size_t capacity_ = 0;
};

}  // namespace softinv::gpu
