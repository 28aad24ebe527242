/* COBS framing with a CRC-32 for the serial link (cov/frame.h). */
#include "cov/frame.h"

#include <string.h>

static const char *const names[COV_CH_LCM_LAST + 1] = {
    NULL, "COV_STATE", "COV_ACTION", "COV_DIGEST", "COV_HEARTBEAT", "COV_THETA", "COV_RECOVER",
};

const char *cov_channel_name(int id)
{
    return id > 0 && id <= COV_CH_LCM_LAST ? names[id] : NULL;
}

int cov_channel_id(const char *name)
{
    for (int k = 1; name && k <= COV_CH_LCM_LAST; k++) {
        const char *a = name, *b = names[k];
        while (*a && *a == *b) {
            a++;
            b++;
        }
        if (*a == *b)
            return k;
    }
    return COV_CH_NONE;
}

/* CRC-32 byte table of the reflected polynomial 0xEDB88320 (entry i is i
 * shifted through 8 rounds; tests/pil/test_frame.c checks it against the
 * bitwise rule): about 5 instructions a byte on the M4F. */
static const uint32_t crc_table[256] = {
    0x00000000u, 0x77073096u, 0xEE0E612Cu, 0x990951BAu, 0x076DC419u, 0x706AF48Fu,
    0xE963A535u, 0x9E6495A3u, 0x0EDB8832u, 0x79DCB8A4u, 0xE0D5E91Eu, 0x97D2D988u,
    0x09B64C2Bu, 0x7EB17CBDu, 0xE7B82D07u, 0x90BF1D91u, 0x1DB71064u, 0x6AB020F2u,
    0xF3B97148u, 0x84BE41DEu, 0x1ADAD47Du, 0x6DDDE4EBu, 0xF4D4B551u, 0x83D385C7u,
    0x136C9856u, 0x646BA8C0u, 0xFD62F97Au, 0x8A65C9ECu, 0x14015C4Fu, 0x63066CD9u,
    0xFA0F3D63u, 0x8D080DF5u, 0x3B6E20C8u, 0x4C69105Eu, 0xD56041E4u, 0xA2677172u,
    0x3C03E4D1u, 0x4B04D447u, 0xD20D85FDu, 0xA50AB56Bu, 0x35B5A8FAu, 0x42B2986Cu,
    0xDBBBC9D6u, 0xACBCF940u, 0x32D86CE3u, 0x45DF5C75u, 0xDCD60DCFu, 0xABD13D59u,
    0x26D930ACu, 0x51DE003Au, 0xC8D75180u, 0xBFD06116u, 0x21B4F4B5u, 0x56B3C423u,
    0xCFBA9599u, 0xB8BDA50Fu, 0x2802B89Eu, 0x5F058808u, 0xC60CD9B2u, 0xB10BE924u,
    0x2F6F7C87u, 0x58684C11u, 0xC1611DABu, 0xB6662D3Du, 0x76DC4190u, 0x01DB7106u,
    0x98D220BCu, 0xEFD5102Au, 0x71B18589u, 0x06B6B51Fu, 0x9FBFE4A5u, 0xE8B8D433u,
    0x7807C9A2u, 0x0F00F934u, 0x9609A88Eu, 0xE10E9818u, 0x7F6A0DBBu, 0x086D3D2Du,
    0x91646C97u, 0xE6635C01u, 0x6B6B51F4u, 0x1C6C6162u, 0x856530D8u, 0xF262004Eu,
    0x6C0695EDu, 0x1B01A57Bu, 0x8208F4C1u, 0xF50FC457u, 0x65B0D9C6u, 0x12B7E950u,
    0x8BBEB8EAu, 0xFCB9887Cu, 0x62DD1DDFu, 0x15DA2D49u, 0x8CD37CF3u, 0xFBD44C65u,
    0x4DB26158u, 0x3AB551CEu, 0xA3BC0074u, 0xD4BB30E2u, 0x4ADFA541u, 0x3DD895D7u,
    0xA4D1C46Du, 0xD3D6F4FBu, 0x4369E96Au, 0x346ED9FCu, 0xAD678846u, 0xDA60B8D0u,
    0x44042D73u, 0x33031DE5u, 0xAA0A4C5Fu, 0xDD0D7CC9u, 0x5005713Cu, 0x270241AAu,
    0xBE0B1010u, 0xC90C2086u, 0x5768B525u, 0x206F85B3u, 0xB966D409u, 0xCE61E49Fu,
    0x5EDEF90Eu, 0x29D9C998u, 0xB0D09822u, 0xC7D7A8B4u, 0x59B33D17u, 0x2EB40D81u,
    0xB7BD5C3Bu, 0xC0BA6CADu, 0xEDB88320u, 0x9ABFB3B6u, 0x03B6E20Cu, 0x74B1D29Au,
    0xEAD54739u, 0x9DD277AFu, 0x04DB2615u, 0x73DC1683u, 0xE3630B12u, 0x94643B84u,
    0x0D6D6A3Eu, 0x7A6A5AA8u, 0xE40ECF0Bu, 0x9309FF9Du, 0x0A00AE27u, 0x7D079EB1u,
    0xF00F9344u, 0x8708A3D2u, 0x1E01F268u, 0x6906C2FEu, 0xF762575Du, 0x806567CBu,
    0x196C3671u, 0x6E6B06E7u, 0xFED41B76u, 0x89D32BE0u, 0x10DA7A5Au, 0x67DD4ACCu,
    0xF9B9DF6Fu, 0x8EBEEFF9u, 0x17B7BE43u, 0x60B08ED5u, 0xD6D6A3E8u, 0xA1D1937Eu,
    0x38D8C2C4u, 0x4FDFF252u, 0xD1BB67F1u, 0xA6BC5767u, 0x3FB506DDu, 0x48B2364Bu,
    0xD80D2BDAu, 0xAF0A1B4Cu, 0x36034AF6u, 0x41047A60u, 0xDF60EFC3u, 0xA867DF55u,
    0x316E8EEFu, 0x4669BE79u, 0xCB61B38Cu, 0xBC66831Au, 0x256FD2A0u, 0x5268E236u,
    0xCC0C7795u, 0xBB0B4703u, 0x220216B9u, 0x5505262Fu, 0xC5BA3BBEu, 0xB2BD0B28u,
    0x2BB45A92u, 0x5CB36A04u, 0xC2D7FFA7u, 0xB5D0CF31u, 0x2CD99E8Bu, 0x5BDEAE1Du,
    0x9B64C2B0u, 0xEC63F226u, 0x756AA39Cu, 0x026D930Au, 0x9C0906A9u, 0xEB0E363Fu,
    0x72076785u, 0x05005713u, 0x95BF4A82u, 0xE2B87A14u, 0x7BB12BAEu, 0x0CB61B38u,
    0x92D28E9Bu, 0xE5D5BE0Du, 0x7CDCEFB7u, 0x0BDBDF21u, 0x86D3D2D4u, 0xF1D4E242u,
    0x68DDB3F8u, 0x1FDA836Eu, 0x81BE16CDu, 0xF6B9265Bu, 0x6FB077E1u, 0x18B74777u,
    0x88085AE6u, 0xFF0F6A70u, 0x66063BCAu, 0x11010B5Cu, 0x8F659EFFu, 0xF862AE69u,
    0x616BFFD3u, 0x166CCF45u, 0xA00AE278u, 0xD70DD2EEu, 0x4E048354u, 0x3903B3C2u,
    0xA7672661u, 0xD06016F7u, 0x4969474Du, 0x3E6E77DBu, 0xAED16A4Au, 0xD9D65ADCu,
    0x40DF0B66u, 0x37D83BF0u, 0xA9BCAE53u, 0xDEBB9EC5u, 0x47B2CF7Fu, 0x30B5FFE9u,
    0xBDBDF21Cu, 0xCABAC28Au, 0x53B39330u, 0x24B4A3A6u, 0xBAD03605u, 0xCDD70693u,
    0x54DE5729u, 0x23D967BFu, 0xB3667A2Eu, 0xC4614AB8u, 0x5D681B02u, 0x2A6F2B94u,
    0xB40BBE37u, 0xC30C8EA1u, 0x5A05DF1Bu, 0x2D02EF8Du,
};

uint32_t cov_frame_crc32(uint32_t crc, const void *data, size_t len)
{
    const uint8_t *p = data;
    crc = ~crc;
    for (size_t i = 0; i < len; i++)
        crc = (crc >> 8) ^ crc_table[(crc ^ p[i]) & 0xFFu];
    return ~crc;
}

/* COBS encoding of the body seq | channel | payload | crc, read through
 * body_at so that the payload is never copied. */
typedef struct body {
    uint8_t head[2];
    const uint8_t *payload;
    int len;
    uint8_t crc[4];
} body;

static uint8_t body_at(const body *b, int i)
{
    if (i < 2)
        return b->head[i];
    if (i < 2 + b->len)
        return b->payload[i - 2];
    return b->crc[i - 2 - b->len];
}

int cov_frame_encode(uint8_t seq, uint8_t channel, const void *payload, int len, uint8_t *out,
                     int cap)
{
    if (len < 0 || len > COV_FRAME_PAYLOAD_MAX || (len > 0 && !payload))
        return -1;
    body b;
    b.head[0] = seq;
    b.head[1] = channel;
    b.payload = payload;
    b.len = len;
    uint32_t c = cov_frame_crc32(0, b.head, 2);
    c = cov_frame_crc32(c, payload, (size_t)len);
    for (int k = 0; k < 4; k++)
        b.crc[k] = (uint8_t)(c >> (8 * k));
    const int n = len + 6;
    if (cap < n + n / 254 + 3)
        return -1;
    int o = 0;
    out[o++] = 0;
    int code_at = o++;
    uint8_t code = 1;
    for (int i = 0; i < n; i++) {
        uint8_t v = body_at(&b, i);
        if (v == 0) {
            out[code_at] = code;
            code_at = o++;
            code = 1;
        } else {
            out[o++] = v;
            if (++code == 0xFF) {
                out[code_at] = code;
                code_at = o++;
                code = 1;
            }
        }
    }
    out[code_at] = code;
    out[o++] = 0;
    return o;
}

void cov_frame_rx_init(cov_frame_rx *r, uint8_t *buf, int cap)
{
    memset(r, 0, sizeof *r);
    r->buf = buf;
    r->cap = cap;
}

/* Decodes buf[0 .. len) in place; the body's length, or -1 if the stuffing
 * is broken (a code that points past the end). */
static int cobs_decode(uint8_t *buf, int len)
{
    int in = 0, out = 0;
    while (in < len) {
        int code = buf[in++];
        if (code == 0 || in + code - 1 > len)
            return -1;
        for (int k = 1; k < code; k++)
            buf[out++] = buf[in++];
        if (code < 0xFF && in < len)
            buf[out++] = 0;
    }
    return out;
}

int cov_frame_rx_byte(cov_frame_rx *r, uint8_t byte)
{
    r->st.bytes++;
    if (byte != 0) {
        if (r->overrun)
            return 0;
        if (r->len >= r->cap) {
            r->overrun = 1;
            r->st.overruns++;
            r->len = 0;
            return 0;
        }
        r->buf[r->len++] = byte;
        return 0;
    }
    /* a zero ends a frame */
    int len = r->len;
    r->len = 0;
    if (r->overrun) {
        r->overrun = 0;
        return 0;
    }
    if (len == 0)
        return 0; /* the leading zero of a frame, or idle zeros */
    int n = cobs_decode(r->buf, len);
    if (n < 0) {
        r->st.cobs_errors++;
        return 0;
    }
    if (n < 6) {
        r->st.short_frames++;
        return 0;
    }
    uint32_t got = (uint32_t)r->buf[n - 4] | ((uint32_t)r->buf[n - 3] << 8) |
                   ((uint32_t)r->buf[n - 2] << 16) | ((uint32_t)r->buf[n - 1] << 24);
    if (cov_frame_crc32(0, r->buf, (size_t)(n - 4)) != got) {
        r->st.crc_errors++;
        return 0;
    }
    r->seq = r->buf[0];
    r->channel = r->buf[1];
    if (r->have_seq)
        r->st.lost += (uint8_t)(r->seq - r->next_seq);
    r->have_seq = 1;
    r->next_seq = (uint8_t)(r->seq + 1u);
    r->payload = r->buf + 2;
    r->payload_len = n - 6;
    r->st.frames++;
    return 1;
}
