// The configuration's value checks that are more than a type and a range: addresses, baud rates,
// the socket path's length, the tool rotation, the recognition model file. Each throws ConfigError
// naming `where`, the key path.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

namespace palpa::daemon::config_schema {

// The WSG 50's serial driver table (protocols.md §1.1) and the rates Linux termios can set.
inline constexpr std::array<std::uint32_t, 8> kGripperBauds{1200,  2400,  4800,  9600,
                                                            19200, 38400, 57600, 115200};
inline constexpr std::array<std::uint32_t, 14> kFingerBauds{
    9600,   19200,  38400,   57600,   115200,  230400,  460800,
    500000, 921600, 1000000, 1500000, 2000000, 3000000, 4000000};

void check_ip_address(const std::string& where, const std::string& address);

template <std::size_t N>
void check_baud(const std::string& where, std::uint32_t baud,
                const std::array<std::uint32_t, N>& allowed);

// sun_path holds 108 bytes including the terminating NUL.
void check_socket_path(const std::string& where, const std::filesystem::path& socket);

// R_f_g (physics.md §1): orthonormal within hand-typed precision, determinant +1.
void check_rotation(const std::string& where, const std::array<double, 9>& r);

// The recognition model names an existing, regular, readable file. Whether it is a model palpa
// can load is the model loader's to say (daemon/recognition_model.hpp), not the configuration's.
void check_model_file(const std::string& where, const std::filesystem::path& model);

}  // namespace palpa::daemon::config_schema
