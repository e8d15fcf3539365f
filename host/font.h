/* font.h - a small bitmap font for text in generated images. */
#ifndef SCANSHADE_HOST_FONT_H
#define SCANSHADE_HOST_FONT_H

#include <stdint.h>

/* Draws s at (x, y) (top left) into an RGB888 image of w x h, each font pixel scale x scale;
 * clipped to the image. */
void font_text(uint8_t *rgb, int w, int h, int x, int y, int scale, const char *s, const uint8_t colour[3]);
/* Width in pixels of s at that scale. */
int font_width(const char *s, int scale);

#endif
