/* A QEMU TCG plugin (plugin API v1, as in qemu-system-arm 7.2) that counts the guest
 * instructions executed between marker functions: from the first instruction of a *_begin marker
 * to the first instruction of the end marker. Built with plain gcc; QEMU exports the qemu_plugin_*
 * symbols, declared here since Debian ships no plugin header.
 *
 *   gcc -shared -fPIC -O2 -o libinsn_count.so insn_count_plugin.c
 *   qemu-system-arm ... -plugin ./libinsn_count.so,out=counts.txt,end=0xADDR,step=0xADDR,...
 *
 * Every argument NAME=0xADDR other than `end`, `end_idle` and `out` names a region that starts at
 * ADDR (a Thumb bit in ADDR is ignored). A bracket closed by the optional `end_idle` marker is
 * filed as NAME_idle (e.g. a control step that found the goal reached and did no work). At exit it
 * writes one line per region:
 *   NAME count=<brackets> mean=<instructions> min=<..> max=<..>
 * each bracket's count including the markers' own few instructions (measure an empty bracket
 * and subtract it).
 *
 * profile=PATH additionally writes, for the first region named, how often each instruction
 * address ran inside its brackets ("0xADDR count" per line; map them to functions with nm). */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef uint64_t qemu_plugin_id_t;
typedef struct qemu_info_t qemu_info_t;
struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS, QEMU_PLUGIN_CB_R_REGS, QEMU_PLUGIN_CB_RW_REGS };
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb* tb);
typedef void (*qemu_plugin_vcpu_udata_cb_t)(unsigned int vcpu_index, void* userdata);
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void* userdata);

void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb* tb);
struct qemu_plugin_insn* qemu_plugin_tb_get_insn(const struct qemu_plugin_tb* tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn* insn);
void qemu_plugin_register_vcpu_insn_exec_inline(struct qemu_plugin_insn* insn,
                                                enum qemu_plugin_op op, void* ptr, uint64_t imm);
void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn* insn,
                                            qemu_plugin_vcpu_udata_cb_t cb,
                                            enum qemu_plugin_cb_flags flags, void* userdata);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb, void* userdata);
void qemu_plugin_outs(const char* string);

__attribute__((visibility("default"))) int qemu_plugin_version = 1;

#define MAX_REGIONS 8
#define END_REGION (-1)
#define END_IDLE (-2)

struct stats {
  uint64_t brackets, total, min, max;
};

struct region {
  char name[32];
  uint64_t addr;
  struct stats closed[2]; /* by `end`, by `end_idle` */
};

static struct region regions[MAX_REGIONS];
static int region_count;
static uint64_t end_addr, end_idle_addr;
static char out_path[512];
static uint64_t executed; /* guest instructions so far (one vCPU) */
static int current = END_REGION;
static uint64_t started;

#define PROFILE_SLOTS (1u << 18) /* Thumb instructions in the first 512 KiB of code */
static char profile_path[512];
static uint64_t* profile;

static void on_profiled_insn(unsigned int vcpu, void* userdata) {
  (void)vcpu;
  if (current == 0) ++profile[(uintptr_t)userdata];
}

static void on_marker(unsigned int vcpu, void* userdata) {
  (void)vcpu;
  const intptr_t k = (intptr_t)userdata;
  if (k == END_REGION || k == END_IDLE) {
    if (current != END_REGION) {
      struct stats* r = &regions[current].closed[k == END_IDLE];
      const uint64_t n = executed - started;
      if (r->brackets == 0 || n < r->min) r->min = n;
      if (n > r->max) r->max = n;
      r->total += n;
      ++r->brackets;
    }
    current = END_REGION;
  } else {
    current = (int)k;
    started = executed;
  }
}

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb* tb) {
  (void)id;
  const size_t n = qemu_plugin_tb_n_insns(tb);
  for (size_t i = 0; i < n; ++i) {
    struct qemu_plugin_insn* insn = qemu_plugin_tb_get_insn(tb, i);
    qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &executed, 1);
    const uint64_t pc = qemu_plugin_insn_vaddr(insn);
    if (profile && pc / 2 < PROFILE_SLOTS)
      qemu_plugin_register_vcpu_insn_exec_cb(insn, on_profiled_insn, QEMU_PLUGIN_CB_NO_REGS,
                                             (void*)(uintptr_t)(pc / 2));
    if (pc == end_addr)
      qemu_plugin_register_vcpu_insn_exec_cb(insn, on_marker, QEMU_PLUGIN_CB_NO_REGS,
                                             (void*)(intptr_t)END_REGION);
    if (end_idle_addr != 0 && pc == end_idle_addr)
      qemu_plugin_register_vcpu_insn_exec_cb(insn, on_marker, QEMU_PLUGIN_CB_NO_REGS,
                                             (void*)(intptr_t)END_IDLE);
    for (int k = 0; k < region_count; ++k)
      if (pc == regions[k].addr)
        qemu_plugin_register_vcpu_insn_exec_cb(insn, on_marker, QEMU_PLUGIN_CB_NO_REGS,
                                               (void*)(intptr_t)k);
  }
}

static void on_exit_report(qemu_plugin_id_t id, void* userdata) {
  (void)id;
  (void)userdata;
  char line[256];
  FILE* out = out_path[0] ? fopen(out_path, "w") : NULL;
  snprintf(line, sizeof line, "total instructions=%" PRIu64 "\n", executed);
  if (out)
    fputs(line, out);
  else
    qemu_plugin_outs(line);
  for (int k = 0; k < region_count; ++k)
    for (int idle = 0; idle < 2; ++idle) {
      const struct stats* r = &regions[k].closed[idle];
      if (idle && r->brackets == 0) continue;
      snprintf(line, sizeof line,
               "%.31s%s count=%" PRIu64 " mean=%.1f min=%" PRIu64 " max=%" PRIu64 "\n",
               regions[k].name, idle ? "_idle" : "", r->brackets,
               r->brackets ? (double)r->total / (double)r->brackets : 0.0, r->min, r->max);
      if (out)
        fputs(line, out);
      else
        qemu_plugin_outs(line);
    }
  if (out) fclose(out);
  FILE* prof = profile ? fopen(profile_path, "w") : NULL;
  if (prof) {
    for (uint64_t i = 0; i < PROFILE_SLOTS; ++i)
      if (profile[i]) fprintf(prof, "0x%" PRIx64 " %" PRIu64 "\n", i * 2, profile[i]);
    fclose(prof);
  }
}

__attribute__((visibility("default"))) int qemu_plugin_install(qemu_plugin_id_t id,
                                                               const qemu_info_t* info, int argc,
                                                               char** argv) {
  (void)info;
  for (int i = 0; i < argc; ++i) {
    const char* eq = strchr(argv[i], '=');
    if (!eq) return -1;
    const size_t key_len = (size_t)(eq - argv[i]);
    const char* value = eq + 1;
    if (key_len == 3 && strncmp(argv[i], "out", 3) == 0) {
      snprintf(out_path, sizeof out_path, "%s", value);
      continue;
    }
    if (key_len == 7 && strncmp(argv[i], "profile", 7) == 0) {
      snprintf(profile_path, sizeof profile_path, "%s", value);
      profile = calloc(PROFILE_SLOTS, sizeof *profile);
      if (!profile) return -1;
      continue;
    }
    const uint64_t addr = strtoull(value, NULL, 0) & ~(uint64_t)1; /* Thumb bit */
    if (key_len == 3 && strncmp(argv[i], "end", 3) == 0) {
      end_addr = addr;
      continue;
    }
    if (key_len == 8 && strncmp(argv[i], "end_idle", 8) == 0) {
      end_idle_addr = addr;
      continue;
    }
    if (region_count == MAX_REGIONS || key_len >= sizeof regions[0].name) return -1;
    struct region* r = &regions[region_count++];
    memcpy(r->name, argv[i], key_len);
    r->name[key_len] = '\0';
    r->addr = addr;
  }
  if (end_addr == 0 || region_count == 0) return -1;
  qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
  qemu_plugin_register_atexit_cb(id, on_exit_report, NULL);
  return 0;
}
