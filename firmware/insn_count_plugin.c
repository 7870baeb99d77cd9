/* A QEMU TCG plugin (plugin API v1, as in qemu-system-arm 7.2) that counts the guest
 * instructions executed between marker functions: from the first instruction of a *_begin marker
 * to the first instruction of the end marker. Built with plain gcc; QEMU exports the qemu_plugin_*
 * symbols, declared here since Debian ships no plugin header.
 *
 *   gcc -shared -fPIC -O2 -o libinsn_count.so insn_count_plugin.c
 *   qemu-system-arm ... -plugin ./libinsn_count.so,out=counts.txt,end=0xADDR,step=0xADDR,...
 *
 * Every argument NAME=0xADDR other than `out`, `profile`, `end`, `end_*` and `as_*` names a region
 * that starts at ADDR (a Thumb bit in ADDR is ignored). A bracket closed by a marker
 * `end_KIND=0xADDR` instead of `end` is filed as NAME_KIND (e.g. end_idle: a control step that
 * found the goal reached and did no work). A marker `as_KIND=0xADDR` run after a bracket's end and
 * before the next bracket begins files that bracket as NAME_KIND instead (for a class known only
 * once the bracketed work is done: computing it inside would count it). At exit it writes one
 * line per region and kind:
 *   NAME[_KIND] count=<brackets> mean=<instructions> min=<..> max=<..>
 * each bracket's count including the markers' own few instructions (measure an empty bracket
 * and subtract it).
 *
 * profile=PATH additionally writes, for the first region named, how often each instruction
 * address ran inside its brackets of the plain kind (closed by `end` and not re-filed: for the
 * step, those that computed a command), "0xADDR count" per line; map them to functions with nm,
 * or to source lines with objdump -d -l of a -g build. */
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
#define MAX_KINDS 6 /* kind 0: closed by `end`; the others named by end_KIND or as_KIND */
#define NO_REGION (-1)

struct stats {
  uint64_t brackets, total, min, max;
};

struct region {
  char name[32];
  uint64_t addr;
  struct stats kinds[MAX_KINDS];
};

/* A marker other than a region's begin: it ends a bracket (end, end_KIND) or re-files the last
 * one (as_KIND). */
struct marker {
  uint64_t addr;
  int kind;
  int refiles;
};

static struct region regions[MAX_REGIONS];
static int region_count;
static char kind_names[MAX_KINDS][32];
static int kind_count = 1; /* kind 0 has no name */
static struct marker markers[2 * MAX_KINDS];
static int marker_count;
static char out_path[512];
static uint64_t executed; /* guest instructions so far (one vCPU) */
static int current = NO_REGION;
static uint64_t started;
/* The last closed bracket, filed when the next one begins (or at exit), so that an as_KIND
 * marker in between can still change its kind. */
static int last_region = NO_REGION, last_kind;
static uint64_t last_count;

#define PROFILE_SLOTS (1u << 18) /* Thumb instructions in the first 512 KiB of code */
static char profile_path[512];
static uint64_t* profile;
/* The open (or last closed) bracket's own counts, added to `profile` once it is filed under the
 * plain kind: the addresses it touched and how often. */
static uint64_t* pending;
static uint32_t* touched;
static uint32_t touched_count;

static void on_profiled_insn(unsigned int vcpu, void* userdata) {
  (void)vcpu;
  if (current != 0) return;
  const uintptr_t slot = (uintptr_t)userdata;
  if (pending[slot]++ == 0) touched[touched_count++] = (uint32_t)slot;
}

static void file_pending_profile(int keep) {
  for (uint32_t i = 0; i < touched_count; ++i) {
    if (keep) profile[touched[i]] += pending[touched[i]];
    pending[touched[i]] = 0;
  }
  touched_count = 0;
}

static void file_last_bracket(void) {
  if (last_region == NO_REGION) return;
  if (profile && last_region == 0) file_pending_profile(last_kind == 0);
  struct stats* r = &regions[last_region].kinds[last_kind];
  if (r->brackets == 0 || last_count < r->min) r->min = last_count;
  if (last_count > r->max) r->max = last_count;
  r->total += last_count;
  ++r->brackets;
  last_region = NO_REGION;
}

static void on_begin(unsigned int vcpu, void* userdata) {
  (void)vcpu;
  file_last_bracket();
  current = (int)(intptr_t)userdata;
  started = executed;
}

static void on_marker(unsigned int vcpu, void* userdata) {
  (void)vcpu;
  const struct marker* m = &markers[(intptr_t)userdata];
  if (m->refiles) {
    if (last_region != NO_REGION) last_kind = m->kind;
    return;
  }
  if (current != NO_REGION) {
    file_last_bracket();
    last_region = current;
    last_kind = m->kind;
    last_count = executed - started;
  }
  current = NO_REGION;
}

static int kind_index(const char* name, size_t len) {
  for (int k = 1; k < kind_count; ++k)
    if (strlen(kind_names[k]) == len && strncmp(kind_names[k], name, len) == 0) return k;
  if (kind_count == MAX_KINDS || len >= sizeof kind_names[0]) return -1;
  memcpy(kind_names[kind_count], name, len);
  kind_names[kind_count][len] = '\0';
  return kind_count++;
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
    for (int k = 0; k < marker_count; ++k)
      if (pc == markers[k].addr)
        qemu_plugin_register_vcpu_insn_exec_cb(insn, on_marker, QEMU_PLUGIN_CB_NO_REGS,
                                               (void*)(intptr_t)k);
    for (int k = 0; k < region_count; ++k)
      if (pc == regions[k].addr)
        qemu_plugin_register_vcpu_insn_exec_cb(insn, on_begin, QEMU_PLUGIN_CB_NO_REGS,
                                               (void*)(intptr_t)k);
  }
}

static void on_exit_report(qemu_plugin_id_t id, void* userdata) {
  (void)id;
  (void)userdata;
  file_last_bracket();
  char line[256];
  FILE* out = out_path[0] ? fopen(out_path, "w") : NULL;
  snprintf(line, sizeof line, "total instructions=%" PRIu64 "\n", executed);
  if (out)
    fputs(line, out);
  else
    qemu_plugin_outs(line);
  for (int k = 0; k < region_count; ++k)
    for (int kind = 0; kind < kind_count; ++kind) {
      const struct stats* r = &regions[k].kinds[kind];
      if (kind && r->brackets == 0) continue;
      snprintf(line, sizeof line,
               "%.31s%s%.31s count=%" PRIu64 " mean=%.1f min=%" PRIu64 " max=%" PRIu64 "\n",
               regions[k].name, kind ? "_" : "", kind_names[kind], r->brackets,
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
  int has_end = 0;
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
      pending = calloc(PROFILE_SLOTS, sizeof *pending);
      touched = calloc(PROFILE_SLOTS, sizeof *touched);
      if (!profile || !pending || !touched) return -1;
      continue;
    }
    const uint64_t addr = strtoull(value, NULL, 0) & ~(uint64_t)1; /* Thumb bit */
    const int is_end =
        key_len >= 3 && strncmp(argv[i], "end", 3) == 0 && (key_len == 3 || argv[i][3] == '_');
    const int is_as = key_len > 3 && strncmp(argv[i], "as_", 3) == 0;
    if (is_end || is_as) {
      if (marker_count == 2 * MAX_KINDS) return -1;
      const size_t skip = is_end ? 4 : 3;
      const int kind = key_len == 3 ? 0 : kind_index(argv[i] + skip, key_len - skip);
      if (kind < 0) return -1;
      markers[marker_count++] = (struct marker){addr, kind, is_as};
      has_end |= is_end && kind == 0;
      continue;
    }
    if (region_count == MAX_REGIONS || key_len >= sizeof regions[0].name) return -1;
    struct region* r = &regions[region_count++];
    memcpy(r->name, argv[i], key_len);
    r->name[key_len] = '\0';
    r->addr = addr;
  }
  if (!has_end || region_count == 0) return -1;
  qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
  qemu_plugin_register_atexit_cb(id, on_exit_report, NULL);
  return 0;
}
