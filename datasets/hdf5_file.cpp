#include "datasets/hdf5_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <limits>
#include <new>

namespace affctx::datasets {

namespace {

// The driver's per-file state. HDF5 fills the public part (`base`), which must come first.
struct ReadOnlyFile {
  H5FD_t base{};
  int fd = -1;
  haddr_t eoa = 0;  // end of the address space HDF5 has set (from the superblock)
  haddr_t eof = 0;  // the file's size
};

ReadOnlyFile* as_file(H5FD_t* file) { return reinterpret_cast<ReadOnlyFile*>(file); }
const ReadOnlyFile* as_file(const H5FD_t* file) { return reinterpret_cast<const ReadOnlyFile*>(file); }

H5FD_t* open_file(const char* name, unsigned flags, hid_t /*fapl*/, haddr_t /*maxaddr*/) {
  if (flags & (H5F_ACC_RDWR | H5F_ACC_TRUNC | H5F_ACC_CREAT | H5F_ACC_EXCL)) return nullptr;  // read-only
  const int fd = ::open(name, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return nullptr;
  struct stat st;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return nullptr;
  }
  auto* file = new (std::nothrow) ReadOnlyFile;  // no exception may cross HDF5's C frames
  if (!file) {
    ::close(fd);
    return nullptr;
  }
  file->fd = fd;
  file->eof = static_cast<haddr_t>(st.st_size);
  return &file->base;
}

herr_t close_file(H5FD_t* file) {
  ReadOnlyFile* f = as_file(file);
  const int rc = ::close(f->fd);
  delete f;
  return rc == 0 ? 0 : -1;
}

// What the driver offers HDF5: nothing beyond reads. Leaving out H5FD_FEAT_ACCUMULATE_METADATA is the point.
herr_t query(const H5FD_t* /*file*/, unsigned long* flags) {
  *flags = 0;
  return 0;
}

haddr_t get_eoa(const H5FD_t* file, H5FD_mem_t /*type*/) { return as_file(file)->eoa; }

herr_t set_eoa(H5FD_t* file, H5FD_mem_t /*type*/, haddr_t addr) {
  as_file(file)->eoa = addr;
  return 0;
}

haddr_t get_eof(const H5FD_t* file, H5FD_mem_t /*type*/) { return as_file(file)->eof; }

// HDF5 has checked that [addr, addr + size) lies below the end of its address space, which a damaged superblock can
// put anywhere. A file opened for reading holds all its metadata and data, so a read past its end is damage: an
// error here, not the zeros the sec2 driver fills in (which, for a size field read as 4 GB, meant writing 4 GB).
herr_t read_bytes(H5FD_t* file, H5FD_mem_t /*type*/, hid_t /*dxpl*/, haddr_t addr, size_t size, void* buffer) {
  const ReadOnlyFile* f = as_file(file);
  if (addr == HADDR_UNDEF || addr > f->eof || size > f->eof - addr) return -1;
  auto* out = static_cast<unsigned char*>(buffer);
  while (size > 0) {
    const ssize_t got = ::pread(f->fd, out, size, static_cast<off_t>(addr));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return -1;  // an error, or the file shrank since it was opened
    out += got;
    addr += static_cast<haddr_t>(got);
    size -= static_cast<size_t>(got);
  }
  return 0;
}

herr_t refuse_write(H5FD_t*, H5FD_mem_t, hid_t, haddr_t, size_t, const void*) { return -1; }

H5FD_class_t make_driver_class() {
  H5FD_class_t cls;
  std::memset(&cls, 0, sizeof cls);  // every callback not set below is "not supported"
#if H5_VERSION_GE(1, 13, 2)
  cls.version = H5FD_CLASS_VERSION;
  cls.value = 600;  // a driver value outside the range HDF5 reserves for its own drivers (0-255)
#endif
  cls.name = "affctx_read_only";
  cls.maxaddr = static_cast<haddr_t>(std::numeric_limits<off_t>::max());
  cls.fc_degree = H5F_CLOSE_WEAK;
  cls.open = open_file;
  cls.close = close_file;
  cls.query = query;
  cls.get_eoa = get_eoa;
  cls.set_eoa = set_eoa;
  cls.get_eof = get_eof;
  cls.read = read_bytes;
  cls.write = refuse_write;
  const H5FD_mem_t dichotomy[] = H5FD_FLMAP_DICHOTOMY;
  std::memcpy(cls.fl_map, dichotomy, sizeof cls.fl_map);
  return cls;
}

// The driver, registered once; HDF5 keeps a pointer to the class, so it lives as long as the process.
hid_t read_only_driver() {
  static const H5FD_class_t cls = make_driver_class();
  static const hid_t id = H5FDregister(&cls);
  return id;
}

}  // namespace

std::string read_string_attribute(hid_t object, const char* name, size_t max_bytes) {
  if (H5Aexists(object, name) <= 0) return "";
  const H5Handle attribute(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
  const H5Handle type(attribute.ok() ? H5Aget_type(attribute.get()) : -1, H5Tclose);
  if (!type.ok() || H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) != 0) return "";
  const size_t size = H5Tget_size(type.get());
  if (size == 0 || size > max_bytes) return "";
  std::string value(size, '\0');
  const H5Handle memory_type(H5Tcopy(H5T_C_S1), H5Tclose);
  if (H5Tset_size(memory_type.get(), size) < 0 || H5Aread(attribute.get(), memory_type.get(), value.data()) < 0)
    return "";
  value.resize(std::strlen(value.c_str()));
  return value;
}

hid_t open_hdf5_read_only(const std::string& path) {
  const hid_t driver = read_only_driver();
  if (driver < 0) return -1;
  const hid_t access = H5Pcreate(H5P_FILE_ACCESS);
  if (access < 0) return -1;
  hid_t file = -1;
  if (H5Pset_driver(access, driver, nullptr) >= 0) file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, access);
  H5Pclose(access);
  return file;
}

}  // namespace affctx::datasets
