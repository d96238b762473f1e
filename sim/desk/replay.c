/*
 * replay.c: the replay page of replay.h.
 *
 * The page is a fixed document (style, markup, script) with the run as one JavaScript
 * object literal (RUN) in front of the script: columns of numbers per control step, the
 * obstacles, the hits, the shortest path. Everything the script needs is in the file.
 */
#include "desk/replay.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ir.h"
#include "nav.h"
#include "robot.h"
#include "sonar_config.h"
#include "world/world_mover.h"

#define MAX_HITS_SHOWN 20000 /* more are thinned: the page stays a few MB at most */

/* Text made safe inside a JavaScript string in an HTML script: quotes, backslashes and
 * markup escaped, controls and non-ASCII as '?'. */
static void put_js_text(FILE *f, const char *s)
{
	fputc('"', f);
	for (; s && *s; s++) {
		unsigned char c = (unsigned char)*s;
		if (c == '"' || c == '\\')
			fprintf(f, "\\%c", c);
		else if (c == '<' || c == '>' || c == '&')
			fprintf(f, "\\x%02x", c);
		else
			fputc(c >= 0x20 && c < 0x7f ? (int)c : '?', f);
	}
	fputc('"', f);
}

/* A number for the page: fixed decimals, "null" when not finite. */
static void put_num(FILE *f, double v, int decimals)
{
	if (!isfinite(v)) {
		fputs("null", f);
		return;
	}
	if (fabs(v) < 0.5 * pow(10.0, -decimals))
		v = 0.0;
	fprintf(f, "%.*f", decimals, v);
}

/* One column of the frames: "name:[v,v,...]". */
#define COLUMN(name, expr, decimals)                  \
	do {                                              \
		fputs(name, f);                               \
		fputs(":[", f);                               \
		for (int i = 0; i < run->n_frames; i++) {     \
			const desk_frame_t *fr = &run->frames[i]; \
			if (i)                                    \
				fputc(',', f);                        \
			put_num(f, (expr), decimals);             \
		}                                             \
		fputs("],\n", f);                             \
	} while (0)

static void put_frames(FILE *f, const world_t *w, const replay_run_t *run)
{
	fputs("f:{\n", f);
	COLUMN("t", fr->t_s, 3);
	COLUMN("x", fr->x_cm, 2);
	COLUMN("y", fr->y_cm, 2);
	COLUMN("h", fr->heading_deg, 2);
	COLUMN("ox", fr->odo_x_cm, 2);
	COLUMN("oy", fr->odo_y_cm, 2);
	COLUMN("oh", fr->odo_heading_deg, 2);
	COLUMN("s0", fr->sonar_cm[0], 0);
	COLUMN("s1", fr->sonar_cm[1], 0);
	COLUMN("s2", fr->sonar_cm[2], 0);
	COLUMN("s3", fr->sonar_cm[3], 0);
	COLUMN("s4", fr->sonar_cm[4], 0);
	COLUMN("fm", fr->fault_mask, 0);
	/* the infrared rangers: their range (null: no reading), and their flags */
	COLUMN("i0", fr->ir_cm[0] == IR_CM_UNUSABLE ? NAN : fr->ir_cm[0], 0);
	COLUMN("i1", fr->ir_cm[1] == IR_CM_UNUSABLE ? NAN : fr->ir_cm[1], 0);
	COLUMN("i2", fr->ir_cm[2] == IR_CM_UNUSABLE ? NAN : fr->ir_cm[2], 0);
	COLUMN("irf", fr->ir_flags, 0);
	COLUMN("st", fr->state, 0);
	COLUMN("d", fr->has_p ? fr->d_cm : NAN, 1);
	COLUMN("a", fr->has_p ? fr->alpha_deg : NAN, 2);
	COLUMN("th", fr->has_p ? fr->theta_deg : NAN, 2);
	COLUMN("sd", fr->side, 0);
	COLUMN("hc", fr->heading_cmd_deg, 2);
	COLUMN("wl", fr->left_cmd, 1);
	COLUMN("wr", fr->right_cmd, 1);
	COLUMN("why", fr->why, 0);
	COLUMN("cl", fr->clearance_cm, 1);
	/* Where each mover is at each step: mKx, mKy (a simulation only: a robot's log has its
	 * own clock, not the world's). */
	for (int k = 0; run->truth && w && k < w->n_movers; k++) {
		char name[16];
		snprintf(name, sizeof name, "m%dx", k);
		COLUMN(name, world_mover_position(&w->movers[k], fr->t_s).x, 1);
		snprintf(name, sizeof name, "m%dy", k);
		COLUMN(name, world_mover_position(&w->movers[k], fr->t_s).y, 1);
	}
	fputs("},\n", f);
}

/* ",x,y" for each of the n points. */
static void put_xy(FILE *f, const geom_vec_t *p, int n)
{
	for (int k = 0; k < n; k++) {
		fputc(',', f);
		put_num(f, p[k].x, 2);
		fputc(',', f);
		put_num(f, p[k].y, 2);
	}
}

static void put_world(FILE *f, const world_t *w)
{
	fputs("obst:[", f);
	for (int i = 0; w && i < w->n_obstacles; i++) {
		const world_obstacle_t *o = &w->obs[i];
		if (i)
			fputc(',', f);
		if (o->kind == WORLD_CIRCLE) {
			fputs("[0,", f);
			put_num(f, o->cx, 2);
			fputc(',', f);
			put_num(f, o->cy, 2);
			fputc(',', f);
			put_num(f, o->r, 2);
			fputc(']', f);
		} else {
			fputs("[1", f);
			put_xy(f, o->v, o->n);
			fputc(']', f);
		}
	}
	fputs("],\n", f);
	fputs("movers:[", f);
	for (int k = 0; w && k < w->n_movers; k++) {
		const world_mover_t *m = &w->movers[k];
		fputs(k ? ",[" : "[", f);
		put_num(f, m->r, 2);
		put_xy(f, m->p, m->n);
		fputc(']', f);
	}
	fputs("],\n", f);
	if (w && w->has_start)
		fprintf(f, "start:[%.2f,%.2f,%.2f],\n", w->x, w->y, w->heading_deg);
	else
		fputs("start:null,\n", f);
	if (w && w->has_goal)
		fprintf(f, "goal:[%.2f,%.2f,%.2f],\n", w->goal_x, w->goal_y, w->goal_tol);
	else
		fputs("goal:null,\n", f);
}

static void put_points(FILE *f, const char *name, const geom_vec_t *p, int n, int max)
{
	int step = (n > max) ? (n + max - 1) / max : 1;
	fprintf(f, "%s:[", name);
	int first = 1;
	for (int i = 0; p && i < n; i += step) {
		if (!isfinite(p[i].x) || !isfinite(p[i].y))
			continue;
		fprintf(f, "%s%.1f,%.1f", first ? "" : ",", p[i].x, p[i].y);
		first = 0;
	}
	fputs("],\n", f);
}

static const char page_head[] =
		"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
		"<title>robot replay</title>\n<style>\n"
		"body{margin:0;font:13px/1.35 sans-serif;color:#222;background:#fff}\n"
		"#bar{padding:6px 8px;background:#f3f3f3;border-bottom:1px solid #ddd}\n"
		"#bar button,#bar select{font:inherit}\n#slider{width:420px;vertical-align:middle}\n"
		"#title{font-family:monospace;font-size:12px;margin:2px 0 4px}\n"
		"#main{display:flex;align-items:flex-start}\n"
		"#info{font-family:monospace;font-size:12px;padding:8px;white-space:pre;min-width:260px}\n"
		"canvas{display:block}\n.k{color:#777}\n"
		"</style></head><body>\n"
		"<div id=\"bar\"><div id=\"title\"></div>\n"
		"<button id=\"play\">play</button>\n"
		"speed <select id=\"speed\"><option>0.25</option><option>0.5</option>"
		"<option selected>1</option><option>2</option><option>4</option><option>8</option>"
		"<option>16</option></select>\n"
		"<input id=\"slider\" type=\"range\" min=\"0\" max=\"1\" step=\"0.02\" value=\"0\">\n"
		"<span id=\"time\"></span></div>\n"
		"<div id=\"main\"><div><canvas id=\"map\"></canvas><canvas id=\"plot\"></canvas></div>\n"
		"<div id=\"info\"></div></div>\n"
		"<output id=\"pose\" hidden></output>\n"
		"<script>\n";

/* The script: reads RUN (above it), lays the map out, draws a frame, runs the controls. */
static const char page_script[] =
		"'use strict';\n"
		"const F=RUN.f,N=F.t.length,T=N?F.t[N-1]:0,D2R=Math.PI/180;\n"
		"const map=document.getElementById('map'),plot=document.getElementById('plot');\n"
		"const mc=map.getContext('2d'),pc=plot.getContext('2d');\n"
		"const slider=document.getElementById('slider'),playB=document.getElementById('play');\n"
		"const speedS=document.getElementById('speed'),timeS=document.getElementById('time');\n"
		"const info=document.getElementById('info'),out=document.getElementById('pose');\n"
		"document.getElementById('title').textContent=RUN.title||'';\n"
		/* layout: everything drawn fits, 20 cm around it */
		"let bb=[1e9,1e9,-1e9,-1e9];\n"
		"function grow(x,y,r){if(x==null||y==null)return;bb[0]=Math.min(bb[0],x-r);bb[1]=Math.min(bb[1],y-r);"
		"bb[2]=Math.max(bb[2],x+r);bb[3]=Math.max(bb[3],y+r);}\n"
		"for(const o of RUN.obst){if(o[0]==0)grow(o[1],o[2],o[3]);else for(let k=1;k<o.length;k+=2)grow(o[k],o[k+1],0);}\n"
		"for(const m of RUN.movers)for(let k=1;k<m.length;k+=2)grow(m[k],m[k+1],m[0]);\n"
		"if(RUN.start)grow(RUN.start[0],RUN.start[1],RUN.body);\n"
		"if(RUN.goal)grow(RUN.goal[0],RUN.goal[1],RUN.goal[2]);\n"
		"for(let i=0;i<N;i++)grow(F.x[i],F.y[i],RUN.body);\n"
		"for(let i=0;i<RUN.hits.length;i+=2)grow(RUN.hits[i],RUN.hits[i+1],0);\n"
		"if(bb[0]>bb[2])bb=[-100,-100,100,100];\n"
		"bb[0]-=20;bb[1]-=20;bb[2]+=20;bb[3]+=20;\n"
		"const S=Math.min(900/(bb[2]-bb[0]),620/(bb[3]-bb[1]));\n"
		"const W=Math.ceil((bb[2]-bb[0])*S),H=Math.ceil((bb[3]-bb[1])*S),OX=-bb[0]*S,OY=bb[3]*S;\n"
		"map.width=W;map.height=H;\n"
		"const PX=x=>OX+x*S,PY=y=>OY-y*S;\n"
		/* the world, once, in its own canvas */
		"const bg=document.createElement('canvas');bg.width=W;bg.height=H;\n"
		"(function(){const c=bg.getContext('2d');c.fillStyle='#fff';c.fillRect(0,0,W,H);\n"
		"const step=(bb[2]-bb[0]>1200||bb[3]-bb[1]>1200)?100:50;c.strokeStyle='#ececec';c.lineWidth=1;c.beginPath();\n"
		"for(let x=Math.ceil(bb[0]/step)*step;x<=bb[2];x+=step){c.moveTo(PX(x),0);c.lineTo(PX(x),H);}\n"
		"for(let y=Math.ceil(bb[1]/step)*step;y<=bb[3];y+=step){c.moveTo(0,PY(y));c.lineTo(W,PY(y));}c.stroke();\n"
		"c.fillStyle='#9e9e9e';c.strokeStyle='#5a5a5a';\n"
		"for(const o of RUN.obst){c.beginPath();if(o[0]==0)c.arc(PX(o[1]),PY(o[2]),o[3]*S,0,2*Math.PI);"
		"else{c.moveTo(PX(o[1]),PY(o[2]));for(let k=3;k<o.length;k+=2)c.lineTo(PX(o[k]),PY(o[k+1]));c.closePath();}"
		"c.fill();c.stroke();}\n"
		"c.strokeStyle='#8e44ad';c.setLineDash([2,3]);for(const m of RUN.movers){c.beginPath();c.moveTo(PX(m[1]),PY(m[2]));"
		"for(let k=3;k<m.length;k+=2)c.lineTo(PX(m[k]),PY(m[k+1]));c.stroke();}c.setLineDash([]);\n"
		"if(RUN.shortest.length){c.strokeStyle='#2e9d3a';c.setLineDash([6,4]);c.beginPath();"
		"for(let i=0;i<RUN.shortest.length;i+=2)(i?c.lineTo:c.moveTo).call(c,PX(RUN.shortest[i]),PY(RUN.shortest[i+1]));"
		"c.stroke();c.setLineDash([]);}\n"
		"if(RUN.goal){const g=RUN.goal;c.strokeStyle='#2e9d3a';c.setLineDash([4,3]);c.beginPath();"
		"c.arc(PX(g[0]),PY(g[1]),Math.max(g[2]*S,2),0,2*Math.PI);c.stroke();c.setLineDash([]);c.lineWidth=2;c.beginPath();"
		"c.moveTo(PX(g[0])-6,PY(g[1])-6);c.lineTo(PX(g[0])+6,PY(g[1])+6);c.moveTo(PX(g[0])-6,PY(g[1])+6);"
		"c.lineTo(PX(g[0])+6,PY(g[1])-6);c.stroke();c.lineWidth=1;}\n"
		"if(RUN.start){const s=RUN.start;c.strokeStyle='#1f5fbf';c.beginPath();c.arc(PX(s[0]),PY(s[1]),RUN.body*S,0,2*Math.PI);c.stroke();}\n"
		"c.fillStyle='#f08c00';for(let i=0;i<RUN.hits.length;i+=2)c.fillRect(PX(RUN.hits[i])-1,PY(RUN.hits[i+1])-1,2,2);\n"
		"c.strokeStyle='#7fa6e0';c.lineWidth=1.5;c.beginPath();for(let i=0;i<N;i++)(i?c.lineTo:c.moveTo).call(c,PX(F.x[i]),PY(F.y[i]));c.stroke();\n"
		/* the body's outline once a second, as in the SVG picture */
		"c.strokeStyle='rgba(31,95,191,0.25)';c.lineWidth=1;let next=0;\n"
		"for(let i=0;i<N;i++)if(F.t[i]>=next){next=Math.floor(F.t[i])+1;c.beginPath();c.arc(PX(F.x[i]),PY(F.y[i]),RUN.body*S,0,2*Math.PI);c.stroke();}\n"
		"c.fillStyle='#333';c.font='12px sans-serif';c.fillText(RUN.truth?'true pose (simulation)':'odometry (robot log)',6,14);\n"
		"const bar=step*S;c.fillRect(W-16-bar,H-14,bar,3);c.fillText(step+' cm',W-16-bar,H-18);})();\n"
		/* plots under the map */
		"const PH=96,PL=46,PLOTS=[['d (cm)',[F.d],['#d62728']],['\\u03b1 (deg)',[F.a],['#9467bd']],"
		"['\\u03b8 (deg)',[F.th],['#2ca02c']],['wheels (cm/s) L/R',[F.wl,F.wr],['#1f77b4','#ff7f0e']]];\n"
		"plot.width=W;plot.height=PH*PLOTS.length+18;\n"
		"const pbg=document.createElement('canvas');pbg.width=plot.width;pbg.height=plot.height;\n"
		"const TX=t=>PL+(W-PL-8)*(T>0?t/T:0);\n"
		"(function(){const c=pbg.getContext('2d');c.fillStyle='#fff';c.fillRect(0,0,pbg.width,pbg.height);c.font='11px sans-serif';\n"
		"PLOTS.forEach((p,k)=>{const y0=k*PH+6,h=PH-18;let lo=1e9,hi=-1e9;\n"
		"for(const s of p[1])for(const v of s)if(v!=null){lo=Math.min(lo,v);hi=Math.max(hi,v);}\n"
		"if(lo>hi){lo=0;hi=1;}if(hi-lo<1){hi+=0.5;lo-=0.5;}\n"
		"c.strokeStyle='#ddd';c.strokeRect(PL,y0,W-PL-8,h);c.fillStyle='#333';c.fillText(p[0],PL+4,y0+11);\n"
		"c.fillText(hi.toFixed(0),2,y0+9);c.fillText(lo.toFixed(0),2,y0+h);\n"
		"if(lo<0&&hi>0){c.strokeStyle='#eee';c.beginPath();const z=y0+h*(hi/(hi-lo));c.moveTo(PL,z);c.lineTo(W-8,z);c.stroke();}\n"
		"p[1].forEach((s,j)=>{c.strokeStyle=p[2][j];c.beginPath();let pen=false;\n"
		"for(let i=0;i<N;i++){const v=s[i];if(v==null){pen=false;continue;}const x=TX(F.t[i]),y=y0+h*(hi-v)/(hi-lo);"
		"if(pen)c.lineTo(x,y);else c.moveTo(x,y);pen=true;}c.stroke();});});\n"
		"c.fillStyle='#333';for(let s=0;s<=T;s+=Math.max(1,Math.ceil(T/10)))c.fillText(s+' s',TX(s)-6,plot.height-4);})();\n"
		/* one frame */
		"const STATES=RUN.states,BEAR=RUN.bearings;\n"
		"function frameAt(t){let lo=0,hi=N-1;if(N==0)return -1;if(t<=F.t[0])return 0;\n"
		"while(lo<hi){const m=(lo+hi+1)>>1;if(F.t[m]<=t)lo=m;else hi=m-1;}return lo;}\n"
		"function hex(v,n){return (v>>>0).toString(16).padStart(n,'0');}\n"
		"function wrap(a){a=(a+180)%360;if(a<0)a+=360;return a-180;}\n"
		"let t=0,playing=false,last=null;\n"
		"function draw(){const i=frameAt(t);mc.drawImage(bg,0,0);pc.drawImage(pbg,0,0);\n"
		"pc.strokeStyle='#000';pc.beginPath();pc.moveTo(TX(t),0);pc.lineTo(TX(t),plot.height-16);pc.stroke();\n"
		"slider.value=t;timeS.textContent=t.toFixed(2)+' / '+T.toFixed(2)+' s';\n"
		"if(i<0){info.textContent='no control step recorded';return;}\n"
		"const x=F.x[i],y=F.y[i],h=F.h[i],r=RUN.body,cx=PX(x),cy=PY(y);\n"
		/* the firmware's angles are in its odometry frame: shown relative to the body */
		"const rel=a=>(h+wrap(a-F.oh[i]))*D2R;\n"
		"const fm=F.fm[i];\n"
		"for(let k=0;k<5;k++){const b=(h+BEAR[k])*D2R,sx=x+r*Math.cos(b),sy=y+r*Math.sin(b);\n"
		"const bad=(fm>>k)&1,rg=F['s'+k][i],far=rg>=RUN.sonarMax,len=bad?30:Math.min(rg,RUN.sonarMax);\n"
		"mc.beginPath();mc.moveTo(PX(sx),PY(sy));mc.arc(PX(sx),PY(sy),len*S,-(b+RUN.cone*D2R),-(b-RUN.cone*D2R));mc.closePath();\n"
		"mc.fillStyle=bad?'rgba(120,120,120,0.15)':'rgba(240,140,0,0.13)';mc.fill();\n"
		"mc.strokeStyle=bad?'#888':'#f08c00';mc.setLineDash(bad||far?[4,3]:[]);mc.beginPath();\n"
		"mc.arc(PX(sx),PY(sy),len*S,-(b+RUN.cone*D2R),-(b-RUN.cone*D2R));mc.stroke();mc.setLineDash([]);\n"
		"mc.fillStyle=bad?'#888':'#b36200';mc.font='10px sans-serif';"
		"mc.fillText(bad?'x':(far?'-':rg),PX(sx+(len+6)*Math.cos(b))-6,PY(sy+(len+6)*Math.sin(b))+3);}\n"
		"const md=[];RUN.movers.forEach((m,k)=>{const X=F['m'+k+'x'];if(!X)return;const mx=X[i],my=F['m'+k+'y'][i];"
		"mc.fillStyle=RUN.moverFill;mc.beginPath();mc.arc(PX(mx),PY(my),m[0]*S,0,2*Math.PI);mc.fill();"
		"mc.strokeStyle='#5b2c6f';mc.stroke();md.push([k,mx,my]);});\n"
		/* the infrared beams (when the robot has rangers): red, dashed for nothing within reach,
	 * grey for a faulty ranger */
		"const IRON=(F.irf[i]>>6)==2,irs=[];\n"
		"for(let k=0;IRON&&k<RUN.irBearings.length;k++){const b=(h+RUN.irBearings[k])*D2R,sx=x+r*Math.cos(b),sy=y+r*Math.sin(b);\n"
		"const v=F['i'+k][i],bad=v==null,far=v==RUN.irFar,len=bad?15:(far?RUN.irMax:v);irs.push(bad?'x':(far?'-':(v==RUN.irNear?'n':v)));\n"
		"mc.strokeStyle=bad?'#888':'#c2185b';mc.lineWidth=2;mc.setLineDash(bad||far?[3,3]:[]);mc.beginPath();mc.moveTo(PX(sx),PY(sy));"
		"mc.lineTo(PX(sx+len*Math.cos(b)),PY(sy+len*Math.sin(b)));mc.stroke();mc.setLineDash([]);mc.lineWidth=1;}\n"
		"mc.fillStyle=RUN.bodyFill;mc.beginPath();mc.arc(cx,cy,r*S,0,2*Math.PI);mc.fill();\n"
		"mc.strokeStyle='#0b3d91';mc.lineWidth=1.5;mc.stroke();\n"
		"mc.strokeStyle='#fff';mc.lineWidth=2;mc.beginPath();mc.moveTo(cx,cy);"
		"mc.lineTo(cx+r*S*Math.cos(h*D2R),cy-r*S*Math.sin(h*D2R));mc.stroke();mc.lineWidth=1;\n"
		"const hcr=rel(F.hc[i]);mc.strokeStyle='#2e9d3a';mc.lineWidth=2;mc.beginPath();"
		"mc.moveTo(cx+r*S*Math.cos(hcr),cy-r*S*Math.sin(hcr));mc.lineTo(cx+(r+35)*S*Math.cos(hcr),cy-(r+35)*S*Math.sin(hcr));"
		"mc.stroke();mc.lineWidth=1;\n"
		"let pline='P     -';\n"
		"if(F.d[i]!=null&&RUN.goal2){const g=RUN.goal2,beta=Math.atan2(g[1]-F.oy[i],g[0]-F.ox[i])/D2R;\n"
		"const pb=rel(beta+F.a[i]),px=x+F.d[i]*Math.cos(pb),py=y+F.d[i]*Math.sin(pb);\n"
		"mc.strokeStyle='#d62728';mc.setLineDash([3,3]);mc.beginPath();mc.moveTo(cx,cy);mc.lineTo(PX(px),PY(py));mc.stroke();mc.setLineDash([]);\n"
		"mc.fillStyle='#d62728';mc.beginPath();mc.arc(PX(px),PY(py),4,0,2*Math.PI);mc.fill();mc.font='bold 11px sans-serif';"
		"mc.fillText('P',PX(px)+5,PY(py)-5);\n"
		"const rr=(r+22)*S,a0=-pb,a1=-(pb+F.th[i]*D2R);mc.strokeStyle='#2ca02c';mc.beginPath();"
		"mc.arc(cx,cy,rr,Math.min(a0,a1),Math.max(a0,a1));mc.stroke();\n"
		"mc.fillStyle='#2ca02c';mc.font='11px sans-serif';mc.fillText('\\u03b8',cx+rr*Math.cos((a0+a1)/2)+3,cy+rr*Math.sin((a0+a1)/2));\n"
		"pline='P     d='+F.d[i].toFixed(1)+' cm  \\u03b1='+F.a[i].toFixed(1)+'\\u00b0';}\n"
		"info.textContent='t     '+F.t[i].toFixed(3)+' s\\nstate '+(STATES[F.st[i]]||F.st[i])+'\\nwhy   '+hex(F.why[i],4)+\n"
		"'\\npose  x='+x.toFixed(1)+' y='+y.toFixed(1)+' h='+h.toFixed(1)+'\\u00b0'+\n"
		"(RUN.truth?'\\nodo   x='+F.ox[i].toFixed(1)+' y='+F.oy[i].toFixed(1)+' h='+F.oh[i].toFixed(1)+'\\u00b0':'')+\n"
		"'\\n'+pline+'\\n\\u03b8     '+(F.th[i]==null?'-':F.th[i].toFixed(1)+'\\u00b0')+'\\n\\u03c3     '+(F.d[i]==null?'-':(F.sd[i]?'R':'L'))+\n"
		"'\\nhc    '+F.hc[i].toFixed(1)+'\\u00b0\\nwheel L='+F.wl[i].toFixed(1)+' R='+F.wr[i].toFixed(1)+' cm/s'+\n"
		"'\\nsonar '+[0,1,2,3,4].map(k=>((F.fm[i]>>k)&1)?'x':(F['s'+k][i]>=RUN.sonarMax?'-':F['s'+k][i])).join(',')+\n"
		"'\\nfault '+hex(F.fm[i],2)+(IRON?'\\nir    '+irs.join(',')+' fault '+hex(F.irf[i]&7,2):'')+"
		"(F.cl[i]!=null&&RUN.truth?'\\nclear '+F.cl[i].toFixed(1)+' cm':'');\n"
		"const d=out.dataset,rect=map.getBoundingClientRect();d.t=F.t[i].toFixed(3);d.x=x.toFixed(2);d.y=y.toFixed(2);d.heading=h.toFixed(2);\n"
		"d.px=cx.toFixed(2);d.py=cy.toFixed(2);d.scale=S.toFixed(6);d.ox=OX.toFixed(3);d.oy=OY.toFixed(3);\n"
		"d.left=(rect.left+window.scrollX).toFixed(1);d.top=(rect.top+window.scrollY).toFixed(1);d.frame=i;\n"
		"for(const [k,mx,my] of md){d['m'+k+'x']=mx.toFixed(1);d['m'+k+'y']=my.toFixed(1);"
		"d['m'+k+'px']=PX(mx).toFixed(2);d['m'+k+'py']=PY(my).toFixed(2);}}\n"
		"function tick(now){if(!playing){last=null;return;}if(last!=null){t+=(now-last)/1000*parseFloat(speedS.value);"
		"if(t>=T){t=T;playing=false;playB.textContent='play';}}last=now;draw();if(playing)requestAnimationFrame(tick);}\n"
		"playB.onclick=()=>{playing=!playing;playB.textContent=playing?'pause':'play';if(playing){if(t>=T)t=0;requestAnimationFrame(tick);}};\n"
		"slider.max=T;slider.oninput=()=>{t=parseFloat(slider.value);draw();};\n"
		"function fromHash(){const m=/[#&]t=([0-9.]+)/.exec(location.hash);if(m){t=Math.min(Math.max(parseFloat(m[1]),0),T);"
		"playing=false;playB.textContent='play';}draw();}\n"
		"window.addEventListener('hashchange',fromHash);fromHash();\n"
		"</script>\n</body></html>\n";

int replay_save_html(const char *path, const world_t *w, const replay_run_t *run)
{
	FILE *f = fopen(path, "w");
	if (!f)
		return -1;
	static const int bearings[] = ROBOT_SONAR_BEARINGS_DEG;
	fputs(page_head, f);
	fputs("const RUN={\ntitle:", f);
	put_js_text(f, run->title);
	fprintf(f, ",\ntruth:%d,body:%.2f,cone:%d,sonarMax:%d,bodyFill:\"%s\",moverFill:\"%s\",\n",
	        run->truth ? 1 : 0, ROBOT_BODY_RADIUS_MM / 10.0, ROBOT_SONAR_CONE_HALF_DEG,
	        SONAR_MAX_CM, REPLAY_BODY_FILL, REPLAY_MOVER_FILL);
	fprintf(f, "bearings:[%d,%d,%d,%d,%d],\n", bearings[0], bearings[1], bearings[2], bearings[3],
	        bearings[4]);
	static const int ir_bearings[IR_COUNT] = IR_BEARINGS_DEG;
	fputs("irBearings:[", f);
	for (int k = 0; k < IR_COUNT; k++)
		fprintf(f, "%s%d", k ? "," : "", ir_bearings[k]);
	fprintf(f, "],irMax:%d,irNear:%d,irFar:%u,\nstates:[", IR_MAX_CM, IR_NEAR_CM, IR_CM_FAR);
	for (int s = 0; s < NAV_STATE_COUNT; s++)
		fprintf(f, "%s\"%s\"", s ? "," : "", nav_state_name((uint8_t)s));
	fputs("],\n", f);
	if (run->has_goal)
		fprintf(f, "goal2:[%.2f,%.2f],\n", run->goal_x, run->goal_y);
	else
		fputs("goal2:null,\n", f);
	put_world(f, w);
	put_points(f, "hits", run->hits, run->n_hits, MAX_HITS_SHOWN);
	put_points(f, "shortest", run->shortest, run->n_shortest, 100000);
	put_frames(f, w, run);
	fputs("};\n", f);
	fputs(page_script, f);
	int rc = ferror(f) ? -1 : 0;
	if (fclose(f) != 0)
		rc = -1;
	return rc;
}
