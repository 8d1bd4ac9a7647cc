/* glTF 2.0 binary writer/reader (see gltf.h).  GLB layout: 12-byte header
 * ("glTF", version 2, total length), a JSON chunk padded with spaces and a
 * BIN chunk padded with zeros, each chunk 4-byte aligned. */
#include "gltf.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GLB_MAGIC 0x46546C67u
#define CHUNK_JSON 0x4E4F534Au
#define CHUNK_BIN 0x004E4942u
#define GL_FLOAT 5126
#define GL_UNSIGNED_BYTE 5121
#define GL_UNSIGNED_SHORT 5123
#define GL_UNSIGNED_INT 5125

static void to_gltf(const double p[3], float g[3])
{
    g[0] = (float)(p[0] / 1000.0);
    g[1] = (float)(p[2] / 1000.0);
    g[2] = (float)(-p[1] / 1000.0);
}

static void from_gltf(const float g[3], double p[3])
{
    p[0] = 1000.0 * (double)g[0];
    p[1] = -1000.0 * (double)g[2];
    p[2] = 1000.0 * (double)g[1];
}

static void put_u32(unsigned char *b, uint32_t v)
{
    b[0] = (unsigned char)v, b[1] = (unsigned char)(v >> 8), b[2] = (unsigned char)(v >> 16),
    b[3] = (unsigned char)(v >> 24);
}

static uint32_t get_u32(const unsigned char *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

static cJSON *vec3(const float v[3])
{
    cJSON *a = cJSON_CreateArray();
    for (int k = 0; k < 3; k++)
        cJSON_AddItemToArray(a, cJSON_CreateNumber((double)v[k]));
    return a;
}

static cJSON *view(size_t offset, size_t length, int target)
{
    cJSON *v = cJSON_CreateObject();
    cJSON_AddNumberToObject(v, "buffer", 0);
    cJSON_AddNumberToObject(v, "byteOffset", (double)offset);
    cJSON_AddNumberToObject(v, "byteLength", (double)length);
    cJSON_AddNumberToObject(v, "target", target);
    return v;
}

static cJSON *accessor(int bufview, int type, size_t count, const char *kind)
{
    cJSON *a = cJSON_CreateObject();
    cJSON_AddNumberToObject(a, "bufferView", bufview);
    cJSON_AddNumberToObject(a, "componentType", type);
    cJSON_AddNumberToObject(a, "count", (double)count);
    cJSON_AddStringToObject(a, "type", kind);
    return a;
}

/* The JSON document for a mesh of nv points (min/max given) and nt triangles. */
static char *build_json(size_t nv, size_t nt, int normals, const float lo[3], const float hi[3],
                        size_t bin_length, const char *comment)
{
    size_t pos_len = 12 * nv, nrm_len = normals ? 12 * nv : 0, idx_len = 12 * nt;
    cJSON *root = cJSON_CreateObject(), *asset = cJSON_AddObjectToObject(root, "asset");
    cJSON_AddStringToObject(asset, "version", "2.0");
    cJSON_AddStringToObject(asset, "generator", "tubetree " TT_VERSION_STRING);
    cJSON *tt = cJSON_AddObjectToObject(cJSON_AddObjectToObject(asset, "extras"), "tubetree");
    cJSON_AddStringToObject(tt, "source_space", "LPS");
    cJSON_AddStringToObject(tt, "unit", "m");
    cJSON_AddStringToObject(tt, "transform", "gx = x/1000, gy = z/1000, gz = -y/1000 (x,y,z LPS mm)");
    const double m[16] = {0.001, 0, 0, 0, 0, 0, -0.001, 0, 0, 0.001, 0, 0, 0, 0, 0, 1};
    cJSON_AddItemToObject(tt, "from_lps_mm", cJSON_CreateDoubleArray(m, 16));
    if (comment)
        cJSON_AddStringToObject(tt, "comment", comment);
    cJSON_AddNumberToObject(root, "scene", 0);
    cJSON *scene = cJSON_CreateObject(), *nodes = cJSON_CreateArray();
    cJSON_AddItemToArray(nodes, cJSON_CreateNumber(0));
    cJSON_AddItemToObject(scene, "nodes", nodes);
    cJSON_AddItemToArray(cJSON_AddArrayToObject(root, "scenes"), scene);
    cJSON *node = cJSON_CreateObject();
    cJSON_AddNumberToObject(node, "mesh", 0);
    cJSON_AddStringToObject(node, "name", "vessel tree");
    cJSON_AddItemToArray(cJSON_AddArrayToObject(root, "nodes"), node);
    cJSON *prim = cJSON_CreateObject(), *attr = cJSON_AddObjectToObject(prim, "attributes");
    cJSON_AddNumberToObject(attr, "POSITION", 0);
    if (normals)
        cJSON_AddNumberToObject(attr, "NORMAL", 1);
    cJSON_AddNumberToObject(prim, "indices", normals ? 2 : 1);
    cJSON_AddNumberToObject(prim, "mode", 4);
    cJSON *mesh = cJSON_CreateObject();
    cJSON_AddStringToObject(mesh, "name", "vessel tree");
    cJSON_AddItemToArray(cJSON_AddArrayToObject(mesh, "primitives"), prim);
    cJSON_AddItemToArray(cJSON_AddArrayToObject(root, "meshes"), mesh);
    cJSON *buf = cJSON_CreateObject();
    cJSON_AddNumberToObject(buf, "byteLength", (double)bin_length);
    cJSON_AddItemToArray(cJSON_AddArrayToObject(root, "buffers"), buf);
    cJSON *views = cJSON_AddArrayToObject(root, "bufferViews");
    cJSON *acc = cJSON_AddArrayToObject(root, "accessors");
    cJSON_AddItemToArray(views, view(0, pos_len, 34962));
    cJSON *pa = accessor(0, GL_FLOAT, nv, "VEC3");
    cJSON_AddItemToObject(pa, "min", vec3(lo));
    cJSON_AddItemToObject(pa, "max", vec3(hi));
    cJSON_AddItemToArray(acc, pa);
    if (normals) {
        cJSON_AddItemToArray(views, view(pos_len, nrm_len, 34962));
        cJSON_AddItemToArray(acc, accessor(1, GL_FLOAT, nv, "VEC3"));
    }
    cJSON_AddItemToArray(views, view(pos_len + nrm_len, idx_len, 34963));
    cJSON_AddItemToArray(acc, accessor(normals ? 2 : 1, GL_UNSIGNED_INT, 3 * nt, "SCALAR"));
    char *text = cJSON_PrintUnformatted(root);
    cJSON_Delete(root);
    return text;
}

tt_status tt_gltf_write(tt_context *ctx, const tt_mesh *mesh, const char *path, const char *comment)
{
    if (mesh->face_size != 3)
        return tt_error(ctx, TT_ERR_USAGE, "%s: glTF export needs triangles", path);
    if (mesh->point_count == 0 || mesh->face_count == 0)
        return tt_error(ctx, TT_ERR_INVALID, "%s: the mesh is empty", path);
    size_t nv = mesh->point_count, nt = mesh->face_count;
    int normals = mesh->normals != NULL;
    size_t bin_len = 12 * nv * (normals ? 2 : 1) + 12 * nt; /* all multiples of 4 */
    if (bin_len > 0xFFFFFFF0u / 2)
        return tt_error(ctx, TT_ERR_LIMIT, "%s: %zu bytes of geometry exceed GLB's 4 GiB",
                        path, bin_len);
    unsigned char *bin = tt_alloc(ctx, bin_len);
    if (!bin)
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for %zu bytes", path, bin_len);
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    float *pos = (float *)bin, *nrm = normals ? pos + 3 * nv : NULL;
    for (size_t i = 0; i < nv; i++) {
        float g[3];
        to_gltf(&mesh->points[3 * i], g);
        for (int k = 0; k < 3; k++) {
            lo[k] = g[k] < lo[k] ? g[k] : lo[k];
            hi[k] = g[k] > hi[k] ? g[k] : hi[k];
        }
        memcpy(&pos[3 * i], g, sizeof g);
        if (nrm) { /* same rotation; unit length (glTF requires it) */
            const float *n = &mesh->normals[3 * i];
            double d[3] = {n[0], n[1], n[2]}, len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (!(len > 0))
                d[0] = 0, d[1] = 0, d[2] = 1, len = 1;
            nrm[3 * i] = (float)(d[0] / len);
            nrm[3 * i + 1] = (float)(d[2] / len);
            nrm[3 * i + 2] = (float)(-d[1] / len);
        }
    }
    uint32_t *idx = (uint32_t *)(bin + 12 * nv * (normals ? 2 : 1));
    memcpy(idx, mesh->faces, 12 * nt);
    char *json = build_json(nv, nt, normals, lo, hi, bin_len, comment);
    if (!json) {
        tt_free(ctx, bin);
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory for the JSON", path);
    }
    size_t jlen = strlen(json), jpad = (4 - jlen % 4) % 4;
    size_t total = 12 + 8 + jlen + jpad + 8 + bin_len;
    unsigned char head[20];
    memcpy(head, "glTF", 4);
    put_u32(head + 4, 2);
    put_u32(head + 8, (uint32_t)total);
    put_u32(head + 12, (uint32_t)(jlen + jpad));
    put_u32(head + 16, CHUNK_JSON);
    unsigned char binhead[8];
    put_u32(binhead, (uint32_t)bin_len);
    put_u32(binhead + 4, CHUNK_BIN);
    tt_output o;
    tt_status st = tt_output_open(ctx, path, &o);
    if (!st) {
        FILE *f = o.file;
        int ok = fwrite(head, 1, 20, f) == 20 && fwrite(json, 1, jlen, f) == jlen &&
                 fwrite("   ", 1, jpad, f) == jpad && fwrite(binhead, 1, 8, f) == 8 &&
                 fwrite(bin, 1, bin_len, f) == bin_len;
        if (ok) {
            st = tt_output_commit(&o);
        } else {
            tt_output_abort(&o);
            st = tt_error(ctx, TT_ERR_IO, "%s: write failed (disk full?)", path);
        }
    }
    cJSON_free(json);
    tt_free(ctx, bin);
    return st;
}

/* ---- reader ---- */

static int json_index(const cJSON *obj, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    return cJSON_IsNumber(v) && v->valuedouble >= 0 && v->valuedouble < 1e9 ? (int)v->valuedouble : -1;
}

/* Locates accessor a's data in bin: returns pointer, count, component type. */
static const unsigned char *accessor_data(const cJSON *doc, int a, const unsigned char *bin,
                                          size_t bin_len, size_t *count, int *ctype,
                                          size_t *elem, const char *want_type)
{
    const cJSON *acc = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(doc, "accessors"), a);
    if (!acc)
        return NULL;
    int bv = json_index(acc, "bufferView"), ct = json_index(acc, "componentType");
    int cnt = json_index(acc, "count"), off = json_index(acc, "byteOffset");
    const cJSON *type = cJSON_GetObjectItemCaseSensitive(acc, "type");
    if (bv < 0 || cnt < 0 || !cJSON_IsString(type) || strcmp(type->valuestring, want_type) != 0)
        return NULL;
    const cJSON *v = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(doc, "bufferViews"), bv);
    if (!v || json_index(v, "buffer") != 0)
        return NULL;
    int voff = json_index(v, "byteOffset"), vlen = json_index(v, "byteLength");
    size_t comps = strcmp(want_type, "VEC3") == 0 ? 3 : 1;
    size_t csize = ct == GL_FLOAT || ct == GL_UNSIGNED_INT ? 4 : ct == GL_UNSIGNED_SHORT ? 2 : ct == GL_UNSIGNED_BYTE ? 1 : 0;
    if (csize == 0 || vlen < 0 || json_index(v, "byteStride") > 0)
        return NULL; /* interleaved data: not written by tubetree */
    size_t start = (size_t)(voff > 0 ? voff : 0) + (size_t)(off > 0 ? off : 0);
    size_t need = (size_t)cnt * comps * csize;
    if (start > bin_len || need > bin_len - start || need > (size_t)vlen)
        return NULL;
    *count = (size_t)cnt;
    *ctype = ct;
    *elem = csize;
    return bin + start;
}

tt_status tt_gltf_read(tt_context *ctx, const char *path, tt_mesh *out)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return tt_error(ctx, TT_ERR_IO, "%s: cannot open for reading", path);
    unsigned char head[20];
    if (fread(head, 1, 20, f) != 20 || get_u32(head) != GLB_MAGIC || get_u32(head + 4) != 2 ||
        get_u32(head + 16) != CHUNK_JSON) {
        fclose(f);
        return tt_error(ctx, TT_ERR_PARSE, "%s: not a glTF 2.0 binary file", path);
    }
    uint32_t total = get_u32(head + 8), jlen = get_u32(head + 12);
    if (total < 28 || jlen > total - 28) {
        fclose(f);
        return tt_error(ctx, TT_ERR_PARSE, "%s: chunk lengths exceed the file length", path);
    }
    size_t rest = total - 20;
    unsigned char *data = tt_alloc(ctx, rest + 1);
    if (!data) {
        fclose(f);
        return tt_error(ctx, TT_ERR_NOMEM, "%s: out of memory", path);
    }
    size_t got = fread(data, 1, rest, f);
    fclose(f);
    tt_status st = TT_OK;
    cJSON *doc = NULL;
    if (got != rest) {
        st = tt_error(ctx, TT_ERR_PARSE, "%s: truncated (%zu of %zu bytes)", path, got + 20,
                      (size_t)total);
        goto done;
    }
    doc = cJSON_ParseWithLength((const char *)data, jlen);
    const unsigned char *binh = data + jlen;
    if (!doc || rest - jlen < 8 || get_u32(binh + 4) != CHUNK_BIN ||
        get_u32(binh) > rest - jlen - 8) {
        st = tt_error(ctx, TT_ERR_PARSE, "%s: bad JSON or BIN chunk", path);
        goto done;
    }
    const unsigned char *bin = binh + 8;
    size_t bin_len = get_u32(binh);
    const cJSON *prim = cJSON_GetArrayItem(
        cJSON_GetObjectItemCaseSensitive(
            cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(doc, "meshes"), 0), "primitives"),
        0);
    const cJSON *attr = cJSON_GetObjectItemCaseSensitive(prim, "attributes");
    int mode = prim && cJSON_GetObjectItemCaseSensitive(prim, "mode") ? json_index(prim, "mode") : 4;
    int ap = json_index(attr, "POSITION"), an = json_index(attr, "NORMAL"), ai = json_index(prim, "indices");
    size_t nv = 0, nn = 0, ni = 0, ep, en, ei;
    int ctp = 0, ctn = 0, cti = 0;
    const unsigned char *P = ap >= 0 ? accessor_data(doc, ap, bin, bin_len, &nv, &ctp, &ep, "VEC3") : NULL;
    const unsigned char *N = an >= 0 ? accessor_data(doc, an, bin, bin_len, &nn, &ctn, &en, "VEC3") : NULL;
    const unsigned char *I = ai >= 0 ? accessor_data(doc, ai, bin, bin_len, &ni, &cti, &ei, "SCALAR") : NULL;
    if (mode != 4 || !P || ctp != GL_FLOAT || (an >= 0 && (!N || ctn != GL_FLOAT || nn != nv)) ||
        (ai >= 0 && (!I || cti == GL_FLOAT))) {
        st = tt_error(ctx, TT_ERR_UNSUPPORTED,
                      "%s: mesh 0 primitive 0 is not float triangles with valid accessors", path);
        goto done;
    }
    if (ai < 0)
        ni = nv;
    if (ni % 3 != 0 || nv == 0) {
        st = tt_error(ctx, TT_ERR_PARSE, "%s: %zu indices do not make triangles", path, ni);
        goto done;
    }
    tt_mesh_free(out);
    st = tt_mesh_reserve(ctx, out, nv, ni / 3, 3, N != NULL, 0);
    if (st)
        goto done;
    for (size_t i = 0; i < nv; i++) {
        float g[3];
        memcpy(g, P + 12 * i, sizeof g);
        from_gltf(g, &out->points[3 * i]);
        if (N) {
            memcpy(g, N + 12 * i, sizeof g);
            out->normals[3 * i] = g[0], out->normals[3 * i + 1] = -g[2], out->normals[3 * i + 2] = g[1];
        }
    }
    for (size_t i = 0; i < ni; i++) {
        uint32_t v = (uint32_t)i;
        if (I) {
            if (ei == 4)
                memcpy(&v, I + 4 * i, 4);
            else if (ei == 2)
                v = (uint32_t)I[2 * i] | (uint32_t)I[2 * i + 1] << 8;
            else
                v = I[i];
        }
        if (v >= nv) {
            tt_mesh_free(out);
            st = tt_error(ctx, TT_ERR_PARSE, "%s: index %u out of range (%zu points)", path, v, nv);
            goto done;
        }
        out->faces[i] = v;
    }
    out->point_count = nv;
    out->face_count = ni / 3;
done:
    cJSON_Delete(doc);
    tt_free(ctx, data);
    return st;
}
