// libssm_cell: the C face of the cell-file loader (ssm/cell.h). Every entry
// catches everything: no exception crosses the C boundary.
// Implements: REQ-CLI-012
// SPDX-License-Identifier: Apache-2.0
#include "ssm/cell.h"

#include <cstring>
#include <map>
#include <new>
#include <string>
#include <vector>

#include "ssm/config/cell_config.hpp"
#include "ssm/json/strict.hpp"

struct ssm_cell {
    ssm::config::CellConfig cc;
    std::vector<std::string> inputs;  // joints the caller gives, in order
};

namespace {

void put(char* err, size_t size, const std::string& text) {
    if (err == nullptr || size == 0)
        return;
    size_t n = text.size() < size - 1 ? text.size() : size - 1;
    while (n > 0 && n < text.size() && (static_cast<unsigned char>(text[n]) & 0xC0) == 0x80)
        --n;  // a message cut to the buffer ends before a whole character, so it stays UTF-8
    std::memcpy(err, text.data(), n);
    err[n] = '\0';
}

const char* name_at(const std::vector<std::string>& names, uint32_t i) {
    return i < names.size() ? names[i].c_str() : nullptr;
}

}  // namespace

extern "C" {

ssm_cell_status ssm_cell_load(const char* path, ssm_cell** out, char* err, size_t err_size) {
    put(err, err_size, "");
    if (out == nullptr) {
        put(err, err_size, "ssm_cell_load: out is NULL");
        return SSM_CELL_BAD_ARGUMENT;
    }
    *out = nullptr;
    if (path == nullptr) {
        put(err, err_size, "ssm_cell_load: path is NULL");
        return SSM_CELL_BAD_ARGUMENT;
    }
    try {
        ssm_cell* cell = new ssm_cell{ssm::config::load_cell_config(path), {}};
        cell->inputs = cell->cc.urdf ? cell->cc.urdf->input_joints : cell->cc.joint_names;
        *out = cell;
        return SSM_CELL_OK;
    } catch (const std::bad_alloc&) {
        put(err, err_size, ssm::json::show_text(path) + ": out of memory");
        return SSM_CELL_NO_MEMORY;
    } catch (const std::exception& e) {
        put(err, err_size, e.what());
        return SSM_CELL_REFUSED;
    } catch (...) {
        put(err, err_size, ssm::json::show_text(path) + ": refused (unknown error)");
        return SSM_CELL_REFUSED;
    }
}

void ssm_cell_free(ssm_cell* cell) { delete cell; }

const ssm_config* ssm_cell_config(const ssm_cell* cell) { return cell ? cell->cc.kernel.get() : nullptr; }
const ssm_chain* ssm_cell_chain(const ssm_cell* cell) { return cell ? cell->cc.chain.get() : nullptr; }
const char* ssm_cell_hash(const ssm_cell* cell) { return cell ? cell->cc.hash.c_str() : nullptr; }
const char* ssm_cell_name(const ssm_cell* cell) { return cell ? cell->cc.name.c_str() : nullptr; }

uint32_t ssm_cell_human_count(const ssm_cell* cell) { return cell ? uint32_t(cell->cc.human.size()) : 0; }
const char* ssm_cell_human_name(const ssm_cell* cell, uint32_t i) {
    return cell ? name_at(cell->cc.human, i) : nullptr;
}
uint32_t ssm_cell_robot_count(const ssm_cell* cell) { return cell ? uint32_t(cell->cc.robot.size()) : 0; }
const char* ssm_cell_robot_name(const ssm_cell* cell, uint32_t i) {
    return cell ? name_at(cell->cc.robot, i) : nullptr;
}
uint32_t ssm_cell_input_joint_count(const ssm_cell* cell) { return cell ? uint32_t(cell->inputs.size()) : 0; }
const char* ssm_cell_input_joint_name(const ssm_cell* cell, uint32_t i) {
    return cell ? name_at(cell->inputs, i) : nullptr;
}

ssm_cell_status ssm_cell_joint_input(const ssm_cell* cell, const double* q, size_t n_q, int64_t capture_ns,
                                     ssm_joint_input* out, char* err, size_t err_size) {
    put(err, err_size, "");
    if (cell == nullptr || out == nullptr || (q == nullptr && n_q > 0)) {
        put(err, err_size, "ssm_cell_joint_input: NULL argument");
        return SSM_CELL_BAD_ARGUMENT;
    }
    if (!cell->cc.chain) {
        put(err, err_size, cell->cc.file + ": the cell has no kinematic chain (robot.chain)");
        return SSM_CELL_NO_CHAIN;
    }
    if (n_q != cell->inputs.size()) {
        put(err, err_size,
            cell->cc.file + ": " + std::to_string(n_q) + " joint values given, the chain " + cell->cc.chain_name +
                " takes " + std::to_string(cell->inputs.size()));
        return SSM_CELL_BAD_ARGUMENT;
    }
    try {
        std::vector<double> kernel_q(q, q + n_q);
        if (cell->cc.urdf) {
            std::map<std::string, double> named;
            for (size_t k = 0; k < n_q; ++k)
                named[cell->inputs[k]] = q[k];
            kernel_q = cell->cc.urdf->joint_values(named);
        }
        ssm_joint_input_init(out);
        out->n_joints = uint32_t(kernel_q.size());
        out->capture_ns = capture_ns;
        for (size_t k = 0; k < kernel_q.size() && k < SSM_MAX_JOINTS; ++k)
            out->q[k] = kernel_q[k];
        return SSM_CELL_OK;
    } catch (const std::bad_alloc&) {
        put(err, err_size, cell->cc.file + ": out of memory");
        return SSM_CELL_NO_MEMORY;
    } catch (const std::exception& e) {
        put(err, err_size, cell->cc.file + ": " + e.what());
        return SSM_CELL_BAD_ARGUMENT;
    }
}

}  // extern "C"
